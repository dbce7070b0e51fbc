# The examples, built against an installed mpuface (tests/package_test.sh does this in CI):
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=<mpuface prefix> && cmake --build build-examples
cmake_minimum_required(VERSION 3.16)
project(mpuface_examples LANGUAGES C CXX)

find_package(mpuface 0.2 REQUIRED)

add_executable(identify_c identify.c)
target_link_libraries(identify_c PRIVATE mpuface::mpuface)

add_executable(identify_cpp identify.cpp)
target_link_libraries(identify_cpp PRIVATE mpuface::mpuface)

# mpuface.h is plain C99.
set_target_properties(identify_c PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)

option(MPUFACE_EXAMPLES_WERROR "Treat warnings as errors (the package test does)" OFF)
if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
  set(warnings -Wall -Wextra -pedantic $<$<BOOL:${MPUFACE_EXAMPLES_WERROR}>:-Werror>)
  target_compile_options(identify_c PRIVATE ${warnings})
  target_compile_options(identify_cpp PRIVATE ${warnings})
endif()
