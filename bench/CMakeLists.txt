find_package(benchmark REQUIRED)
file(GLOB MPUFACE_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM MPUFACE_BENCH_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/load_client.cpp)
add_executable(mpuface_bench ${MPUFACE_BENCH_SOURCES})
target_link_libraries(mpuface_bench PRIVATE mpuface_all benchmark::benchmark benchmark::benchmark_main)
target_compile_options(mpuface_bench PRIVATE ${MPUFACE_WARNINGS})
target_compile_definitions(mpuface_bench PRIVATE MPUFACE_SHARED_DATA="${CMAKE_SOURCE_DIR}/../shared/data")

# mpuface_load: the HTTP load client of `mpuface serve`. A separate process that speaks
# only HTTP, so it links cpp-httplib and not the mpuface library.
add_executable(mpuface_load ${CMAKE_CURRENT_SOURCE_DIR}/load_client.cpp)
target_link_libraries(mpuface_load PRIVATE PkgConfig::HTTPLIB nlohmann_json::nlohmann_json
                                           CLI11::CLI11 Threads::Threads)
target_compile_options(mpuface_load PRIVATE ${MPUFACE_WARNINGS})
