# One library, one folder per layer. Every .cpp under src/lgl/ belongs to lgl::lgl, except the
# DQN sources (src/lgl/agents/dqn/), which pull in libtorch and live in lgl_dqn so that no other
# command pays libtorch's start-up.
file(GLOB_RECURSE LGL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lgl/*.cpp)
list(FILTER LGL_SOURCES EXCLUDE REGEX "/lgl/agents/dqn/")
add_library(lgl ${LGL_SOURCES})
add_library(lgl::lgl ALIAS lgl)
target_include_directories(lgl PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
                                      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# LGL_DATA_DIR: the source tree's data/, for the tests and benchmarks built here; the library itself asks
# lgl::data_dir(), which also knows the installed copy.
target_compile_definitions(lgl PUBLIC $<BUILD_INTERFACE:LGL_DATA_DIR="${PROJECT_SOURCE_DIR}/data">)
set_source_files_properties(lgl/util/data_dir.cpp PROPERTIES COMPILE_DEFINITIONS
  "LGL_SOURCE_DATA_DIR=\"${PROJECT_SOURCE_DIR}/data\";LGL_INSTALL_DATA_DIR=\"${CMAKE_INSTALL_FULL_DATADIR}/lgl\"")
target_link_libraries(lgl PUBLIC fmt::fmt nlohmann_json::nlohmann_json yaml-cpp Eigen3::Eigen
                          PRIVATE clingo::clingo PkgConfig::CAIRO)
# lgl::version_text(): the project version and the commit the build was made from, read on every build
# (lgl_commit.h is rewritten only when it changed, so only version.cpp recompiles then).
set(LGL_COMMIT_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/lgl_commit.h)
add_custom_target(lgl_commit
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${LGL_COMMIT_HEADER}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/lgl/util/write_commit.cmake
  BYPRODUCTS ${LGL_COMMIT_HEADER}
  COMMENT "" VERBATIM)
add_dependencies(lgl lgl_commit)
set_source_files_properties(lgl/util/version.cpp PROPERTIES COMPILE_DEFINITIONS "LGL_VERSION=\"${PROJECT_VERSION}\""
                            INCLUDE_DIRECTORIES ${CMAKE_CURRENT_BINARY_DIR}/generated)

file(GLOB LGL_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(lgl_cli ${LGL_CLI_SOURCES})
set_target_properties(lgl_cli PROPERTIES OUTPUT_NAME lgl)
target_link_libraries(lgl_cli PRIVATE lgl::lgl CLI11::CLI11)

# The DQN baseline (libtorch): library lgl_dqn and executable lgl-dqn, which `lgl train-dqn` and
# `lgl run --agent dqn` exec, so that no other command loads libtorch (~1 s start-up).
if(LGL_WITH_TORCH)
  find_package(Torch REQUIRED)
  file(GLOB LGL_DQN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lgl/agents/dqn/*.cpp)
  add_library(lgl_dqn ${LGL_DQN_SOURCES})
  target_link_libraries(lgl_dqn PUBLIC lgl::lgl PRIVATE torch)
  file(GLOB LGL_DQN_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/dqn/*.cpp)
  if(LGL_DQN_CLI_SOURCES)
    add_executable(lgl_dqn_cli ${LGL_DQN_CLI_SOURCES})
    set_target_properties(lgl_dqn_cli PROPERTIES OUTPUT_NAME lgl-dqn)
    target_link_libraries(lgl_dqn_cli PRIVATE lgl_dqn CLI11::CLI11)
  endif()
endif()

# `cmake --install`: the library with its headers and CMake package (find_package(lgl), target lgl::lgl), the
# programs and the data files (docs/library.md).
install(TARGETS lgl EXPORT lglTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY lgl/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/lgl
        FILES_MATCHING PATTERN "*.hpp" PATTERN "dqn" EXCLUDE)  # the DQN's headers need libtorch
install(TARGETS lgl_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(TARGET lgl_dqn_cli)
  install(TARGETS lgl_dqn_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})  # lgl runs it from its own folder
endif()
