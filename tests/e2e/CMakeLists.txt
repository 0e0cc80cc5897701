# End-to-end: the real host, the in-tree plugins, small manifests.
add_executable(imrl_e2e_tests e2e_test.cpp phases_test.cpp)
target_link_libraries(imrl_e2e_tests PRIVATE GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json ZLIB::ZLIB
                      imrl_warnings)
target_compile_definitions(imrl_e2e_tests PRIVATE IMRL_HOST="$<TARGET_FILE:imrl>"
                           IMRL_E2E_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
add_dependencies(imrl_e2e_tests imrl)
get_property(in_tree_plugins GLOBAL PROPERTY IMRL_IN_TREE_PLUGINS)
add_dependencies(imrl_e2e_tests ${in_tree_plugins})
gtest_discover_tests(imrl_e2e_tests TEST_PREFIX "e2e." DISCOVERY_TIMEOUT 60
                     PROPERTIES ENVIRONMENT "IMRL_PLUGIN_PATH=")
