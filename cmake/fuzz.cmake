# libFuzzer targets, one per reader, one for the service's request bodies and one for the
# sharded search's messages:
# tests/fuzz/fuzz_<name>.cpp. Configure a separate build with clang:
#   cmake -S . -B build-fuzz -DMPUFACE_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "MPUFACE_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++)")
endif()
set(MPUFACE_SANITIZE -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined)
foreach(lib mpuface_core mpuface_io)
  target_compile_options(${lib} PRIVATE ${MPUFACE_SANITIZE} -g)
  target_link_options(${lib} PUBLIC -fsanitize=address,undefined)
endforeach()
file(GLOB MPUFACE_FUZZERS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/fuzz/fuzz_*.cpp)
foreach(src IN LISTS MPUFACE_FUZZERS)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined -g
                                         ${MPUFACE_WARNINGS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/host)
  target_link_libraries(${name} PRIVATE mpuface_io)
endforeach()
# The template format depends on nothing but Eigen and mpuface/error.hpp: compiled straight in.
if(TARGET fuzz_template)
  target_sources(fuzz_template PRIVATE ${CMAKE_SOURCE_DIR}/gallery/bake/template_format.cpp
                                       ${CMAKE_SOURCE_DIR}/gallery/bake/template_prune.cpp)
  target_include_directories(fuzz_template PRIVATE ${CMAKE_SOURCE_DIR}/gallery
                                                   ${CMAKE_SOURCE_DIR}/kernels)
endif()
# The ranks' messages of a sharded search (host/identify/wire.cpp): header-only dependencies.
if(TARGET fuzz_wire)
  target_sources(fuzz_wire PRIVATE ${CMAKE_SOURCE_DIR}/host/identify/wire.cpp)
  target_include_directories(fuzz_wire PRIVATE ${CMAKE_SOURCE_DIR}/gallery
                                               ${CMAKE_SOURCE_DIR}/kernels)
endif()
# The service's request-body path (Content-Type, ?format=, sniffing, every reader, the JSON
# errors): its sources compiled straight in, with nlohmann-json and spdlog (the 5xx log line).
if(TARGET fuzz_http_body)
  find_package(nlohmann_json REQUIRED)
  find_package(spdlog REQUIRED)
  find_package(Threads REQUIRED)
  target_sources(fuzz_http_body PRIVATE ${CMAKE_SOURCE_DIR}/host/api/status.cpp
                                        ${CMAKE_SOURCE_DIR}/host/service/scan_body.cpp
                                        ${CMAKE_SOURCE_DIR}/host/service/http_errors.cpp
                                        ${CMAKE_SOURCE_DIR}/host/service/http_message.cpp)
  target_link_libraries(fuzz_http_body PRIVATE nlohmann_json::nlohmann_json spdlog::spdlog
                                               Threads::Threads)
endif()
