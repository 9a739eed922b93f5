cmake_minimum_required(VERSION 3.25)
project(lgl VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

option(LGL_BUILD_TESTS "Build the unit tests" ON)
option(LGL_BUILD_BENCH "Build the benchmarks" ON)
option(LGL_BUILD_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
option(LGL_WITH_TORCH "Build the DQN baseline (needs libtorch)" ON)

add_compile_options(-Wall -Wextra)
# Several build trees of one checkout compile the same sources: share the work when ccache is there.
find_program(LGL_CCACHE ccache)
if(LGL_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${LGL_CCACHE})
endif()
if(LGL_BUILD_FUZZ)
  # Instrument the whole library for coverage-guided fuzzing; the fuzz targets link the runtime.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(nlohmann_json 3 REQUIRED)
find_package(fmt REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)

# clingo: libclingo.so from Debian's gringo package, headers fetched by scripts/setup.
find_path(CLINGO_INCLUDE_DIR clingo.hh HINTS ${PROJECT_SOURCE_DIR}/third_party/clingo/include REQUIRED NO_DEFAULT_PATH)
find_library(CLINGO_LIBRARY NAMES clingo REQUIRED)
add_library(clingo::clingo SHARED IMPORTED)
set_target_properties(clingo::clingo PROPERTIES IMPORTED_LOCATION "${CLINGO_LIBRARY}"
  INTERFACE_INCLUDE_DIRECTORIES "${CLINGO_INCLUDE_DIR}")

include(GNUInstallDirs)
add_subdirectory(src)
# The CMake package of `cmake --install` (docs/library.md).
include(CMakePackageConfigHelpers)
set(LGL_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/lgl)
install(EXPORT lglTargets NAMESPACE lgl:: DESTINATION ${LGL_CMAKE_DIR})
configure_package_config_file(cmake/lglConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/lglConfig.cmake
                              INSTALL_DESTINATION ${LGL_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/lglConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/lglConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/lglConfigVersion.cmake
        DESTINATION ${LGL_CMAKE_DIR})
install(DIRECTORY data/ DESTINATION ${CMAKE_INSTALL_DATADIR}/lgl)
if(LGL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(LGL_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(LGL_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
