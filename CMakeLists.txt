cmake_minimum_required(VERSION 3.25)
project(mpuface VERSION 0.2.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MPUFACE_WERROR "Treat compiler warnings as errors" OFF)
option(MPUFACE_BUILD_TESTS "Build the GoogleTest suites" ON)
option(MPUFACE_BUILD_BENCH "Build the Google Benchmark binary" ON)
option(MPUFACE_FUZZ "Build only the libFuzzer targets (needs clang)" OFF)

set(MPUFACE_WARNINGS -Wall -Wextra)
# GCC 12 at -O3 reports a false -Wrestrict inside libstdc++ for `"literal" + std::string`
# (GCC bug 105651); it says nothing about our code, so it is turned off for GCC 12 only.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  list(APPEND MPUFACE_WARNINGS -Wno-restrict)
endif()
if(MPUFACE_WERROR)
  list(APPEND MPUFACE_WARNINGS -Werror)
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
# Every static part is linked into the shared library of the C / C++ API (cmake/package.cmake).
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
# libpng: the depth images of the io module (read) and the renders of synth (written).
find_package(PNG REQUIRED)

if(NOT MPUFACE_FUZZ)
  find_package(OpenCL REQUIRED)
  find_package(OpenMP REQUIRED)
  find_package(CLI11 REQUIRED)
  find_package(nlohmann_json 3 REQUIRED)
  find_package(spdlog REQUIRED)
  find_package(Threads REQUIRED)
  find_package(embree 3 REQUIRED)
  find_package(OpenMesh REQUIRED)
  find_package(SQLite3 REQUIRED)
  # The HTTP service (`mpuface serve`) over the Engine: Boost.Beast and Asio (headers) with
  # OpenSSL for HTTPS; cpp-httplib is the HTTP client of the load generator and the tests.
  find_package(Boost 1.74 REQUIRED)
  find_package(OpenSSL REQUIRED)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
endif()

# The modules, one static library a folder, in their dependency order (cmake/modules.cmake,
# docs/architecture.md). The kernels, the reference face and the evaluation's plotting script are
# embedded into generated sources at build time, so that the binary needs no data files.
include(cmake/modules.cmake)
if(MPUFACE_FUZZ)
  include(cmake/fuzz.cmake)
  return()
endif()

# The version reports carry: the project version and the commit the build is of, in a header
# regenerated at every build (cmake/git_describe.cmake; written at configure time too, so that
# it exists before the first build).
set(MPUFACE_GIT_HEADER_DIR ${CMAKE_BINARY_DIR}/generated)
set(MPUFACE_GIT_DESCRIBE_ARGS -DSRC=${CMAKE_SOURCE_DIR}
                              -DOUT=${MPUFACE_GIT_HEADER_DIR}/mpuface_git_describe.h -P
                              ${CMAKE_SOURCE_DIR}/cmake/git_describe.cmake)
execute_process(COMMAND ${CMAKE_COMMAND} ${MPUFACE_GIT_DESCRIBE_ARGS})
add_custom_target(mpuface_git_describe ALL COMMAND ${CMAKE_COMMAND} ${MPUFACE_GIT_DESCRIBE_ARGS}
                  BYPRODUCTS ${MPUFACE_GIT_HEADER_DIR}/mpuface_git_describe.h VERBATIM)
set_property(SOURCE host/eval/eval.cpp host/api/version.cpp APPEND PROPERTY COMPILE_DEFINITIONS
             MPUFACE_VERSION="${PROJECT_VERSION}")
foreach(target mpuface_eval mpuface_api)
  add_dependencies(${target} mpuface_git_describe)
  target_include_directories(${target} PRIVATE ${MPUFACE_GIT_HEADER_DIR})
endforeach()

# Every module, for the command line, the tests and the benchmarks.
add_library(mpuface_all INTERFACE)
foreach(module IN LISTS MPUFACE_MODULES)
  target_link_libraries(mpuface_all INTERFACE mpuface_${module})
endforeach()

# The installable package: libmpuface.so with mpuface.h and engine.hpp, find_package(mpuface).
include(cmake/package.cmake)

file(GLOB MPUFACE_CLI_SOURCES CONFIGURE_DEPENDS host/cli/*.cpp)
add_executable(mpuface_cli ${MPUFACE_CLI_SOURCES})
# Unity batches: every command includes the header-only CLI11, whose code generation costs ~9 s a
# translation unit; 3 batches instead of 18 files take 120 s of compile CPU instead of 186 s.
set_target_properties(mpuface_cli PROPERTIES OUTPUT_NAME mpuface UNITY_BUILD ON
                                             UNITY_BUILD_BATCH_SIZE 6)
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/include_roots/cli)
file(CREATE_LINK ${CMAKE_SOURCE_DIR}/host/cli ${CMAKE_BINARY_DIR}/include_roots/cli/cli SYMBOLIC)
target_include_directories(mpuface_cli PRIVATE ${CMAKE_BINARY_DIR}/include_roots/cli)
target_link_libraries(mpuface_cli PRIVATE mpuface_all CLI11::CLI11)
target_compile_options(mpuface_cli PRIVATE ${MPUFACE_WARNINGS})
# Sharded search across the ranks of an mpirun job (host/cli/mpi_ranks.cpp): Open MPI where it
# is installed (scripts/setup installs it); without it, `search --shards` runs as one rank.
find_package(MPI COMPONENTS CXX QUIET)
if(MPI_CXX_FOUND)
  target_link_libraries(mpuface_cli PRIVATE MPI::MPI_CXX)
  target_compile_definitions(mpuface_cli PRIVATE MPUFACE_HAVE_MPI=1)
  set(MPUFACE_HAVE_MPI ON)
else()
  message(STATUS "mpuface: no MPI found: search --shards runs as one process")
  set(MPUFACE_HAVE_MPI OFF)
endif()

# The tool that writes the reference face asset (host/face/reference_face.hpp).
add_executable(mpuface_reference_face host/tools/make_reference_face.cpp)
target_link_libraries(mpuface_reference_face PRIVATE mpuface_synth)
target_compile_options(mpuface_reference_face PRIVATE ${MPUFACE_WARNINGS})
# The study of which face regions identify expressions best (docs/results.md,
# scripts/region_study.py reads its output).
add_executable(mpuface_region_study host/tools/region_study.cpp)
target_link_libraries(mpuface_region_study PRIVATE mpuface_all)
target_compile_options(mpuface_region_study PRIVATE ${MPUFACE_WARNINGS})

# The Python module `mpuface` (host/python/module.cpp, pybind11 from Debian's pybind11-dev):
# built into build/python/ when pybind11 is found, installed into the Python path.
# Debian's interpreter, whose dist-packages hold numpy and pytest, not a version manager's first
# python3 on the PATH.
if(EXISTS /usr/bin/python3 AND NOT DEFINED Python3_EXECUTABLE)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
find_package(pybind11 CONFIG QUIET)
if(pybind11_FOUND AND Python3_FOUND)
  pybind11_add_module(mpuface_python MODULE NO_EXTRAS host/python/module.cpp)
  set_target_properties(mpuface_python PROPERTIES OUTPUT_NAME mpuface
                        LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
  target_link_libraries(mpuface_python PRIVATE mpuface_api)
  target_compile_options(mpuface_python PRIVATE ${MPUFACE_WARNINGS})
  install(TARGETS mpuface_python LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages)
else()
  message(STATUS "pybind11 not found: the Python module is not built (apt install pybind11-dev)")
endif()

if(MPUFACE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MPUFACE_BUILD_BENCH)
  add_subdirectory(bench)
endif()

