# packlab: porous random sphere packings by void expansion, and their degree of heterogeneity.
cmake_minimum_required(VERSION 3.25)
# C must be enabled: Debian's VTK pulls MPI::MPI_C (see docs/RENDERING notes in shared/).
project(packlab VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PACKLAB_NATIVE "Optimise for this machine's CPU (-march=native); the binary may not run elsewhere" OFF)
option(PACKLAB_BUILD_TESTS "Build the tests" ON)
option(PACKLAB_BUILD_BENCH "Build the benchmarks" ON)

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
# g++ 12 reports false -Wrestrict positives inside std::string operator+ (GCC bug 105329).
add_compile_options(-Wno-restrict)
# No code of ours reads errno after maths calls; without this, every sqrt checks for it.
add_compile_options(-fno-math-errno)
if(PACKLAB_NATIVE)
  add_compile_options(-march=native)
endif()

# ASan + UBSan for everything built here (libraries, executables, tests, the dlopen'ed plugins),
# compile and link flags both; any UBSan report ends the process. scripts/sanitize.sh runs it.
# The GUI is left out of this build (Qt and VTK's GUI stack add nothing the sanitized labels run).
option(PACKLAB_SANITIZE "Build with -fsanitize=address,undefined (scripts/sanitize.sh)" OFF)
if(PACKLAB_SANITIZE)
  set(PACKLAB_SANITIZE_FLAGS -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_compile_options(${PACKLAB_SANITIZE_FLAGS})
  add_link_options(${PACKLAB_SANITIZE_FLAGS})
endif()

find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(fmt REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(ZLIB REQUIRED)  # crc32 for the PNG pHYs chunk (core/render image_file)

# Install layout and plugins. Every in-tree plugin (packlab_add_plugin) is built into one folder,
# which the build tree's packlab discovers; installed, they go to <prefix>/lib/packlab/plugins.
include(GNUInstallDirs)
set(PACKLAB_PLUGIN_OUTPUT_DIR "${PROJECT_BINARY_DIR}/plugins-out")
set(PACKLAB_PLUGIN_INSTALL_DIR "${CMAKE_INSTALL_LIBDIR}/packlab/plugins")
# Build tree: CMake's absolute build RPATHs. Install: relative, so the prefix can move.
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
include(cmake/packlabPlugin.cmake)

add_subdirectory(core)
add_subdirectory(core/render)
add_subdirectory(headless)
add_subdirectory(plugins)
if(NOT PACKLAB_SANITIZE)
  add_subdirectory(gui)
endif()

# packlabConfig.cmake: find_package(packlab) for third-party plugins (plugins/examples/).
include(CMakePackageConfigHelpers)
set(PACKLAB_CMAKE_INSTALL_DIR "${CMAKE_INSTALL_LIBDIR}/cmake/packlab")
install(EXPORT packlabTargets NAMESPACE packlab:: DESTINATION "${PACKLAB_CMAKE_INSTALL_DIR}")
configure_package_config_file(cmake/packlabConfig.cmake.in "${PROJECT_BINARY_DIR}/packlabConfig.cmake"
  INSTALL_DESTINATION "${PACKLAB_CMAKE_INSTALL_DIR}"
  PATH_VARS PACKLAB_PLUGIN_INSTALL_DIR CMAKE_INSTALL_BINDIR)
write_basic_package_version_file("${PROJECT_BINARY_DIR}/packlabConfigVersion.cmake"
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES "${PROJECT_BINARY_DIR}/packlabConfig.cmake" "${PROJECT_BINARY_DIR}/packlabConfigVersion.cmake"
  cmake/packlabPlugin.cmake DESTINATION "${PACKLAB_CMAKE_INSTALL_DIR}")
# The plugin folder exists in every install, with or without plugins in it.
install(DIRECTORY DESTINATION "${PACKLAB_PLUGIN_INSTALL_DIR}")

if(PACKLAB_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PACKLAB_BUILD_BENCH)
  add_subdirectory(bench)
endif()
