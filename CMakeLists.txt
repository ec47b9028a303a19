cmake_minimum_required(VERSION 3.25)
project(recoil VERSION 0.2.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(RECOIL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(RECOIL_BUILD_TESTS "Build the test suite" ON)
option(RECOIL_WITH_TORCH "Build the libtorch parts (trainer, mlp policy)" ON)
option(RECOIL_FUZZ "Build only the libFuzzer targets of tests/fuzz (clang, ASan + UBSan)" OFF)

add_compile_options(-Wall -Wextra)
if(RECOIL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Build tree mirrors the install tree: bin/recoil finds ../lib/recoil/plugins.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(RECOIL_PLUGIN_OUTPUT_DIR ${PROJECT_BINARY_DIR}/lib/recoil/plugins)

include(GNUInstallDirs)
# The replay page's template and scripts, under <prefix>/share in both trees.
set(RECOIL_REPLAY_RELDIR ${CMAKE_INSTALL_DATADIR}/recoil/replay)
find_package(PkgConfig REQUIRED)
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED COMPONENTS filesystem)
find_package(tomlplusplus 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

if(RECOIL_FUZZ)
  add_subdirectory(tests/fuzz)
  return()
endif()

include(cmake/RecoilPlugin.cmake)

add_subdirectory(core)
add_subdirectory(tools/web)
if(RECOIL_WITH_TORCH)
  find_package(Torch REQUIRED)
  add_subdirectory(core/learning)
  add_subdirectory(core/deploy)
endif()
add_custom_target(recoil_plugins)
add_subdirectory(plugins)
add_subdirectory(tools)
if(RECOIL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# ---- Install: the `recoil` binary, first-party plugins, and the plugin SDK ----
# (headers, the recoil::sdk target, recoil_add_plugin()).
include(CMakePackageConfigHelpers)
install(FILES
  core/include/recoil/plugin_abi.h
  core/include/recoil/sdk.hpp
  core/include/recoil/mixer.hpp
  core/include/recoil/checked_config.hpp
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/recoil)
install(DIRECTORY core/include/recoil/testing DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/recoil)
install(TARGETS recoil_sdk EXPORT recoilTargets)
install(EXPORT recoilTargets NAMESPACE recoil:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/recoil)
configure_package_config_file(cmake/recoilConfig.cmake.in ${PROJECT_BINARY_DIR}/recoilConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/recoil PATH_VARS CMAKE_INSTALL_LIBDIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/recoilConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/recoilConfig.cmake ${PROJECT_BINARY_DIR}/recoilConfigVersion.cmake
  cmake/RecoilPlugin.cmake DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/recoil)
