# The installable package: libmpuface.so, whose only exports are the C ABI (mpuface.h)
# and the C++ Engine API (engine.hpp with scan.hpp), the public headers, the `mpuface` command and
# a CMake package: find_package(mpuface) gives the imported target mpuface::mpuface.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# The shared library is the API module's objects, taken from the static `mpuface_api` (compiled
# once, with PIC), plus the modules below it from their static libraries, linked privately. Only the API's
# objects are its own: the version script exports the API and hides everything else, the static
# parts included, so that its users see no internal symbol (and cannot clash with one).
get_target_property(MPUFACE_PIC mpuface_api POSITION_INDEPENDENT_CODE)
if(NOT MPUFACE_PIC)
  message(FATAL_ERROR "libmpuface.so needs the static mpuface built with "
                      "CMAKE_POSITION_INDEPENDENT_CODE ON")
endif()
set(MPUFACE_EXPORTS_MAP ${CMAKE_SOURCE_DIR}/cmake/mpuface_exports.map)
add_library(mpuface_shared SHARED)
target_sources(mpuface_shared PRIVATE $<TARGET_OBJECTS:mpuface_api>)
set_target_properties(mpuface_shared PROPERTIES OUTPUT_NAME mpuface EXPORT_NAME mpuface
                      # SOVERSION 1 since 0.2.0: mpuface_settings gained struct_size and the
                      # identify result its timings (one ABI break; settings grow by appending).
                      VERSION ${PROJECT_VERSION} SOVERSION 1 LINKER_LANGUAGE CXX
                      LINK_DEPENDS ${MPUFACE_EXPORTS_MAP})
target_include_directories(mpuface_shared
  PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/host/include>
         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# engine.hpp needs C++17 (std::string_view); scan.hpp includes Eigen/Core.
target_compile_features(mpuface_shared INTERFACE cxx_std_17)
target_link_libraries(mpuface_shared PUBLIC Eigen3::Eigen PRIVATE mpuface_api)
target_link_options(mpuface_shared PRIVATE "LINKER:--version-script=${MPUFACE_EXPORTS_MAP}"
                    "LINKER:--no-undefined")

set(MPUFACE_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/mpuface)
install(TARGETS mpuface_shared EXPORT mpufaceTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# Only the public headers of the API (engine.hpp includes defaults.hpp, quality.hpp, scan.hpp and
# scan_options.hpp):
# error.hpp, scan_io.hpp, manifest.hpp are internal.
install(FILES ${CMAKE_SOURCE_DIR}/host/include/mpuface/mpuface.h
              ${CMAKE_SOURCE_DIR}/host/include/mpuface/engine.hpp
              ${CMAKE_SOURCE_DIR}/host/include/mpuface/defaults.hpp
              ${CMAKE_SOURCE_DIR}/host/include/mpuface/quality.hpp
              ${CMAKE_SOURCE_DIR}/host/include/mpuface/scan.hpp
              ${CMAKE_SOURCE_DIR}/host/include/mpuface/scan_options.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/mpuface)
install(EXPORT mpufaceTargets NAMESPACE mpuface:: DESTINATION ${MPUFACE_CMAKE_DIR})
configure_package_config_file(${CMAKE_SOURCE_DIR}/cmake/mpufaceConfig.cmake.in
                              ${CMAKE_BINARY_DIR}/package/mpufaceConfig.cmake
                              INSTALL_DESTINATION ${MPUFACE_CMAKE_DIR})
# 0.x: a new minor version may change the API.
write_basic_package_version_file(${CMAKE_BINARY_DIR}/package/mpufaceConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/package/mpufaceConfig.cmake
              ${CMAKE_BINARY_DIR}/package/mpufaceConfigVersion.cmake
        DESTINATION ${MPUFACE_CMAKE_DIR})

# The command line is defined after this file is included: install it once the directory is read.
function(mpuface_install_cli)
  install(TARGETS mpuface_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()
cmake_language(DEFER CALL mpuface_install_cli)
