# The runtime's own pieces (runner, results, hashing), with in-tree plugins linked in statically.
add_executable(imrl_runtime_tests runner_test.cpp results_test.cpp combination_test.cpp)
target_link_libraries(imrl_runtime_tests PRIVATE imrl::runtime imrl_gridworld_impl imrl_q_learning_impl
                      imrl_count_novelty_impl GTest::gtest GTest::gtest_main imrl_warnings)
# The learner reports' writer is private to the runtime; its tests include it from there.
target_include_directories(imrl_runtime_tests PRIVATE ${PROJECT_SOURCE_DIR}/framework/runtime/src/run)
gtest_discover_tests(imrl_runtime_tests TEST_PREFIX "runtime." DISCOVERY_TIMEOUT 60)
