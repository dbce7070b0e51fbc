# Package test: `cmake --install` of this build, examples/ built against the installed
# package with find_package(mpuface), both examples run on a tiny built-in dataset. It needs the
# whole build (the `all` target) done, which CI does before ctest.
add_test(NAME package.find_package_example
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/package_test.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR}
                 ${CMAKE_COMMAND} ${CMAKE_C_COMPILER} ${CMAKE_CXX_COMPILER})
set_tests_properties(package.find_package_example PROPERTIES TIMEOUT 300)
