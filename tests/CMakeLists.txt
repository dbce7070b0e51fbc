find_package(GTest REQUIRED)
include(GoogleTest)

# Suites whose tests share one expensive fixture built once a process (a synthetic dataset and
# its evaluation, an enrolled gallery, compiled kernels) run as one CTest test each, named after
# the suite: one test a process would build the fixture once a test. EvalRun's 7 tests took 183 s
# of the 2 cores as 7 processes and take 14 s as one. The others are discovered one test each.
# (per module below: MPUFACE_GROUPED_<module>)
set(MPUFACE_GROUPED_eval EvalRun MatchSideBySide)
set(MPUFACE_GROUPED_api ApiEngine ApiCGallery)
set(MPUFACE_GROUPED_match MatchAdaptiveOcl MatchAdaptiveCpu)
set(MPUFACE_GROUPED_face LandmarksFrameRefine)
set(MPUFACE_GROUPED_mpu GalleryMpu)

function(mpuface_test_binary target library)
  cmake_parse_arguments(PARSE_ARGV 2 arg "UNITY" "" "GROUPED")
  set(sources ${arg_UNPARSED_ARGUMENTS})
  add_executable(${target} ${sources})
  # UNITY: batches of 8 files, so that GoogleTest and Eigen are compiled once a batch, not once a
  # file (the one test binary before the split by module: 222 s of CPU instead of ~350 s).
  # Helpers in a file's anonymous namespace then need names of their own within the batch: the
  # compiler says which when they clash.
  if(arg_UNITY)
    set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
  endif()
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/common)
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

# One folder and one test binary a module (mpuface_<module>_tests), in the modules' order; the
# shared test helpers are in common/. The io tests link the I/O core alone (what the fuzzers
# build); the others link every module, since most of them make their inputs with the synthetic
# scanner and enroll them. A module's folder may hold several batches: see UNITY above.
set(MPUFACE_TEST_MODULES io geometry mpu registration cl embree face bake match identify store
                         enroll api service synth eval)
foreach(module IN LISTS MPUFACE_TEST_MODULES)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*_test.cpp)
  if(NOT sources)
    message(FATAL_ERROR "tests/${module}/ has no *_test.cpp")
  endif()
  # The io tests (small, and compiled as separate files before the split) stay out of unity
  # batches; their helpers share names across files.
  if(module STREQUAL "io")
    mpuface_test_binary(mpuface_io_tests mpuface_io ${sources})
    target_link_libraries(mpuface_io_tests PRIVATE PNG::PNG)  # the depth tests write PNGs
  else()
    mpuface_test_binary(mpuface_${module}_tests mpuface_all ${sources} UNITY
                        GROUPED ${MPUFACE_GROUPED_${module}})
  endif()
endforeach()
# The depth-image tests write PNGs with libpng; the service tests' client is cpp-httplib's.
target_link_libraries(mpuface_service_tests PRIVATE PNG::PNG PkgConfig::HTTPLIB)

# Command-line tests: each runs the real binary and checks its exit status and output.
include(${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_tests.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_formats_tests.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_bench_tests.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_eval_tests.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_service_tests.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_package_tests.cmake)

# The include graph against the module table (cmake/modules.cmake), and the checker itself on a
# tree with planted violations.
add_test(NAME layering.include_graph
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/layering/check_layering.py
                 ${CMAKE_BINARY_DIR}/modules.txt ${CMAKE_SOURCE_DIR})
add_test(NAME layering.self_test
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/layering/check_layering.py
                 --self-test)

# Every fuzz corpus file replayed through its target's entry point (tests/fuzz/replay_main.cpp):
# one CTest test a target, in the normal build, without libFuzzer.
file(GLOB MPUFACE_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_*.cpp)
add_executable(mpuface_fuzz_replay ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/replay_main.cpp
                                   ${MPUFACE_FUZZ_SOURCES})
target_link_libraries(mpuface_fuzz_replay PRIVATE mpuface_all)
target_compile_options(mpuface_fuzz_replay PRIVATE ${MPUFACE_WARNINGS})
foreach(src IN LISTS MPUFACE_FUZZ_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  string(REGEX REPLACE "^fuzz_" "" target ${name})
  set_source_files_properties(${src} PROPERTIES COMPILE_DEFINITIONS
                              LLVMFuzzerTestOneInput=mpuface_fuzz_${target})
  file(GLOB corpus CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/${target}/*)
  if(NOT corpus)
    message(FATAL_ERROR "tests/fuzz/corpus/${target}/ is empty: the fuzz target ${name} needs seeds")
  endif()
  add_test(NAME fuzz_replay.${target} COMMAND mpuface_fuzz_replay ${target} ${corpus})
endforeach()

# The Python module (host/python/module.cpp) with pytest, as /usr/bin/python3 runs it (not a
# python3 that a version manager put first on the PATH); the example script beside it.
if(TARGET mpuface_python)
  add_test(NAME python.module
           COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python.module PROPERTIES TIMEOUT 600 ENVIRONMENT
    "PYTHONPATH=$<TARGET_FILE_DIR:mpuface_python>;MPUFACE_CLI=$<TARGET_FILE:mpuface_cli>;MPUFACE_TEST_TMP=${CMAKE_BINARY_DIR}/python_tests;OMP_WAIT_POLICY=passive")
  add_test(NAME python.example_cmc
           COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/examples/python/cmc.py --subjects 3
                   --out ${CMAKE_BINARY_DIR}/python_example)
  set_tests_properties(python.example_cmc PROPERTIES TIMEOUT 600 ENVIRONMENT
    "PYTHONPATH=$<TARGET_FILE_DIR:mpuface_python>;MPUFACE_CLI=$<TARGET_FILE:mpuface_cli>;OMP_WAIT_POLICY=passive")
endif()
