# DQN tests, built only with LGL_WITH_TORCH. The observation/reward tests need no torch and get
# their own small executable; the learner tests link lgl_dqn (libtorch).
set(DQN_FEATURE_TESTS ${CMAKE_CURRENT_SOURCE_DIR}/kinematics_observation_test.cpp
                      ${CMAKE_CURRENT_SOURCE_DIR}/highway_reward_test.cpp)
file(GLOB DQN_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM DQN_TESTS ${DQN_FEATURE_TESTS})

add_executable(lgl_test_dqn_features ${DQN_FEATURE_TESTS})
target_link_libraries(lgl_test_dqn_features PRIVATE lgl::lgl GTest::gtest_main)
gtest_discover_tests(lgl_test_dqn_features DISCOVERY_TIMEOUT 60)

add_executable(lgl_test_dqn ${DQN_TESTS})
target_link_libraries(lgl_test_dqn PRIVATE lgl_dqn GTest::gtest_main)
target_compile_definitions(lgl_test_dqn PRIVATE LGL_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
if(TARGET lgl_dqn_cli)
  target_compile_definitions(lgl_test_dqn PRIVATE LGL_DQN_CLI="$<TARGET_FILE:lgl_dqn_cli>")
  add_dependencies(lgl_test_dqn lgl_dqn_cli)
endif()
gtest_discover_tests(lgl_test_dqn DISCOVERY_TIMEOUT 120)
