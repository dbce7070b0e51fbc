cmake_minimum_required(VERSION 3.25)
project(mpuface VERSION 0.1.0 LANGUAGES C CXX)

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

# Kernels: kernels/*.cl and kernels/*.h become one generated source, so that the binary needs no
# kernel files at run time (see cmake/embed_kernels.cmake).
file(GLOB MPUFACE_KERNEL_FILES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/kernels/*.cl
     ${CMAKE_SOURCE_DIR}/kernels/*.h)
set(MPUFACE_KERNELS_CPP ${CMAKE_BINARY_DIR}/generated/kernels_embedded.cpp)
add_custom_command(
  OUTPUT ${MPUFACE_KERNELS_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUT=${MPUFACE_KERNELS_CPP} "-DFILES=${MPUFACE_KERNEL_FILES}"
          -P ${CMAKE_SOURCE_DIR}/cmake/embed_kernels.cmake
  DEPENDS ${MPUFACE_KERNEL_FILES} ${CMAKE_SOURCE_DIR}/cmake/embed_kernels.cmake
  COMMENT "Embedding OpenCL kernels"
  VERBATIM)
# The evaluation's plotting script, embedded the same way (mpuface::eval_embedded), so that
# `mpuface eval` can write it next to its data without a source tree.
set(MPUFACE_EVAL_SCRIPTS ${CMAKE_SOURCE_DIR}/host/eval/plot_eval.py)
set(MPUFACE_EVAL_SCRIPTS_CPP ${CMAKE_BINARY_DIR}/generated/eval_embedded.cpp)
add_custom_command(
  OUTPUT ${MPUFACE_EVAL_SCRIPTS_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUT=${MPUFACE_EVAL_SCRIPTS_CPP} "-DFILES=${MPUFACE_EVAL_SCRIPTS}"
          -DNAMESPACE=eval_embedded -DFROM=host/eval/
          -P ${CMAKE_SOURCE_DIR}/cmake/embed_kernels.cmake
  DEPENDS ${MPUFACE_EVAL_SCRIPTS} ${CMAKE_SOURCE_DIR}/cmake/embed_kernels.cmake
  COMMENT "Embedding the evaluation's plotting script"
  VERBATIM)

# The I/O core: no dependency but Eigen, so that the fuzzers can build it alone.
file(GLOB MPUFACE_IO_SOURCES CONFIGURE_DEPENDS host/core/*.cpp host/io/*.cpp)
add_library(mpuface_io STATIC ${MPUFACE_IO_SOURCES})
target_include_directories(mpuface_io PUBLIC host/include PRIVATE host)
target_link_libraries(mpuface_io PUBLIC Eigen3::Eigen)
target_compile_options(mpuface_io PRIVATE ${MPUFACE_WARNINGS})

if(MPUFACE_FUZZ)
  include(cmake/fuzz.cmake)
  return()
endif()

find_package(OpenCL REQUIRED)
find_package(OpenMP REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(spdlog REQUIRED)
find_package(Threads REQUIRED)
find_package(embree 3 REQUIRED)
find_package(OpenMesh REQUIRED)
find_package(PNG REQUIRED)
find_package(SQLite3 REQUIRED)

file(GLOB MPUFACE_LIB_SOURCES CONFIGURE_DEPENDS host/cl/*.cpp host/geometry/*.cpp host/synth/*.cpp
     host/landmarks/*.cpp host/match/*.cpp host/eval/*.cpp host/api/*.cpp
     gallery/*/*.cpp)
add_library(mpuface STATIC ${MPUFACE_LIB_SOURCES} ${MPUFACE_KERNELS_CPP}
                            ${MPUFACE_EVAL_SCRIPTS_CPP})
target_include_directories(mpuface PUBLIC host/include ${CMAKE_SOURCE_DIR}/kernels
                                   ${CMAKE_SOURCE_DIR}/gallery PRIVATE host)
target_compile_definitions(mpuface PUBLIC CL_HPP_TARGET_OPENCL_VERSION=120
                                          CL_HPP_MINIMUM_OPENCL_VERSION=120)
target_link_libraries(mpuface PUBLIC mpuface_io OpenCL::OpenCL OpenMP::OpenMP_CXX spdlog::spdlog
                                     nlohmann_json::nlohmann_json Threads::Threads
                              PRIVATE embree OpenMeshCore OpenMeshTools PNG::PNG SQLite::SQLite3)
target_compile_options(mpuface PRIVATE ${MPUFACE_WARNINGS})
# The version reports carry: the project version and the commit the build was configured at.
execute_process(COMMAND git describe --always --dirty WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                OUTPUT_VARIABLE MPUFACE_GIT_DESCRIBE OUTPUT_STRIP_TRAILING_WHITESPACE
                ERROR_QUIET)
if(NOT MPUFACE_GIT_DESCRIBE)
  set(MPUFACE_GIT_DESCRIBE "unknown commit")
endif()
set_property(SOURCE host/eval/eval.cpp host/api/version.cpp APPEND PROPERTY COMPILE_DEFINITIONS
             MPUFACE_VERSION="${PROJECT_VERSION}" MPUFACE_GIT_DESCRIBE="${MPUFACE_GIT_DESCRIBE}")

# The HTTP service (`mpuface serve`, issue 8) over the Engine: cpp-httplib from Debian.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
file(GLOB MPUFACE_SERVICE_SOURCES CONFIGURE_DEPENDS host/service/*.cpp)
add_library(mpuface_service STATIC ${MPUFACE_SERVICE_SOURCES})
target_include_directories(mpuface_service PRIVATE host)
target_link_libraries(mpuface_service PUBLIC mpuface PkgConfig::HTTPLIB)
target_compile_options(mpuface_service PRIVATE ${MPUFACE_WARNINGS})

# The installable package: libmpuface.so with mpuface.h and engine.hpp, find_package(mpuface).
include(cmake/package.cmake)

file(GLOB MPUFACE_CLI_SOURCES CONFIGURE_DEPENDS host/cli/*.cpp)
add_executable(mpuface_cli ${MPUFACE_CLI_SOURCES})
# Unity batches: every command includes the header-only CLI11, whose code generation costs ~9 s a
# translation unit; 3 batches instead of 18 files take 120 s of compile CPU instead of 186 s.
set_target_properties(mpuface_cli PROPERTIES OUTPUT_NAME mpuface UNITY_BUILD ON
                                             UNITY_BUILD_BATCH_SIZE 6)
target_include_directories(mpuface_cli PRIVATE host)
target_link_libraries(mpuface_cli PRIVATE mpuface mpuface_service CLI11::CLI11)
target_compile_options(mpuface_cli PRIVATE ${MPUFACE_WARNINGS})

if(MPUFACE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MPUFACE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
