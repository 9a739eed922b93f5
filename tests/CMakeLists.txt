# One GoogleTest executable per layer folder: tests/<layer>/*.cpp -> lgl_test_<layer>.
find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB TEST_LAYERS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${TEST_LAYERS})
  if(IS_DIRECTORY ${dir} AND NOT dir MATCHES "/dqn$")  # tests/dqn needs libtorch: own rules below
    get_filename_component(layer ${dir} NAME)
    file(GLOB sources CONFIGURE_DEPENDS ${dir}/*.cpp)
    if(sources)
      add_executable(lgl_test_${layer} ${sources})
      target_link_libraries(lgl_test_${layer} PRIVATE lgl::lgl GTest::gtest_main GTest::gmock clingo::clingo)
      target_compile_definitions(lgl_test_${layer} PRIVATE
        LGL_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared" LGL_CLI="$<TARGET_FILE:lgl_cli>")
      add_dependencies(lgl_test_${layer} lgl_cli)
      if(TARGET lgl_dqn_cli)  # tests that run lgl-dqn (skipped without it) must not run a stale one
        add_dependencies(lgl_test_${layer} lgl_dqn_cli)
      endif()
      gtest_discover_tests(lgl_test_${layer} DISCOVERY_TIMEOUT 60)
    endif()
  endif()
endforeach()
if(LGL_WITH_TORCH)
  add_subdirectory(dqn)
endif()
# The installed CMake package, used by a program outside the source tree (examples/custom_planner).
add_test(NAME Install.AProgramBuildsAgainstTheInstalledPackage
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/check_install.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/install_check)
