find_package(GTest REQUIRED)
include(GoogleTest)

# io_*_test.cpp cover the I/O core alone (mpuface_io); the rest link the whole library.
file(GLOB MPUFACE_IO_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/io_*_test.cpp)
file(GLOB MPUFACE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
list(REMOVE_ITEM MPUFACE_TEST_SOURCES ${MPUFACE_IO_TEST_SOURCES})

function(mpuface_test_binary target library)
  add_executable(${target} ${ARGN})
  target_include_directories(${target} PRIVATE ${CMAKE_SOURCE_DIR}/host ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${target} PRIVATE ${library} GTest::gtest GTest::gtest_main)
  target_compile_options(${target} PRIVATE ${MPUFACE_WARNINGS})
  target_compile_definitions(
    ${target} PRIVATE MPUFACE_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
                      MPUFACE_SHARED_DATA="${CMAKE_SOURCE_DIR}/../shared/data"
                      MPUFACE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

mpuface_test_binary(mpuface_io_tests mpuface_io ${MPUFACE_IO_TEST_SOURCES})
if(MPUFACE_TEST_SOURCES)
  mpuface_test_binary(mpuface_tests mpuface_service ${MPUFACE_TEST_SOURCES})
endif()

# Command-line tests: each runs the real binary and checks its exit status and output.
include(${CMAKE_CURRENT_SOURCE_DIR}/cli_tests.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/cli_bench_tests.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/cli_eval_tests.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/cli_service_tests.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/cli_package_tests.cmake)
