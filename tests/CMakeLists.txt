find_package(GTest REQUIRED)
include(GoogleTest)

# io_*_test.cpp cover the I/O core alone (mpuface_io); the rest link the whole library.
file(GLOB MPUFACE_IO_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/io_*_test.cpp)
file(GLOB MPUFACE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
list(REMOVE_ITEM MPUFACE_TEST_SOURCES ${MPUFACE_IO_TEST_SOURCES})

# Suites whose tests share one expensive fixture built once a process (a synthetic dataset and
# its evaluation, an enrolled gallery, compiled kernels) run as one CTest test each, named after
# the suite: one test a process would build the fixture once a test. EvalRun's 7 tests took 183 s
# of the 2 cores as 7 processes and take 14 s as one. The others are discovered one test each.
set(MPUFACE_GROUPED_SUITES EvalRun ApiEngine ApiCGallery MatchSideBySide MatchAdaptiveOcl
                           MatchAdaptiveCpu LandmarksFrameRefine GalleryMpu)

function(mpuface_test_binary target library)
  cmake_parse_arguments(PARSE_ARGV 2 arg "UNITY" "" "GROUPED")
  set(sources ${arg_UNPARSED_ARGUMENTS})
  add_executable(${target} ${sources})
  # UNITY: batches of 8 files, so that GoogleTest and Eigen are compiled once a batch, not once a
  # file (mpuface_tests: 222 s of CPU instead of ~350 s). Helpers in a file's anonymous namespace
  # then need names of their own within the batch: the compiler says which when they clash.
  if(arg_UNITY)
    set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
  endif()
  target_include_directories(${target} PRIVATE ${CMAKE_SOURCE_DIR}/host ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${target} PRIVATE ${library} GTest::gtest GTest::gtest_main)
  target_compile_options(${target} PRIVATE ${MPUFACE_WARNINGS})
  target_compile_definitions(
    ${target} PRIVATE MPUFACE_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
                      MPUFACE_SHARED_DATA="${CMAKE_SOURCE_DIR}/../shared/data"
                      MPUFACE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  set(groups "")
  foreach(suite IN LISTS arg_GROUPED)
    add_test(NAME ${suite} COMMAND ${target} --gtest_filter=${suite}.*)
    set_tests_properties(${suite} PROPERTIES TIMEOUT 300)
    list(APPEND groups "${suite}.*")
  endforeach()
  set(filter "*")  # all, or all but the groups: "*-A.*:B.*"
  if(groups)
    list(JOIN groups ":" groups)
    set(filter "*-${groups}")
  endif()
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 TEST_FILTER "${filter}"
                       PROPERTIES TIMEOUT 300)
endfunction()

mpuface_test_binary(mpuface_io_tests mpuface_io ${MPUFACE_IO_TEST_SOURCES})
if(MPUFACE_TEST_SOURCES)
  mpuface_test_binary(mpuface_tests mpuface_service ${MPUFACE_TEST_SOURCES} UNITY
                      GROUPED ${MPUFACE_GROUPED_SUITES})
endif()

# Command-line tests: each runs the real binary and checks its exit status and output.
include(${CMAKE_CURRENT_SOURCE_DIR}/cli_tests.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/cli_bench_tests.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/cli_eval_tests.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/cli_service_tests.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/cli_package_tests.cmake)
