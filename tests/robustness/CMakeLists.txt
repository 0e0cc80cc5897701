# Robustness: bad plugin files, plugins that fail inside a sweep (throw, non-finite values, crash,
# hang), the per-run store, interruption and resume. The fixture plugins are built as
# imrl_add_plugin builds a plugin (hidden visibility, no undefined symbols), into folders of their
# own apart from the built-in plugin folder; tests reach them through plugin_path or copies.
set(robustness_plugin_dir ${CMAKE_CURRENT_BINARY_DIR}/plugins)

function(robustness_fixture target output_dir output_name source)
  add_library(${target} MODULE fixtures/${source})
  target_link_libraries(${target} PRIVATE imrl::sdk imrl_warnings)
  set_target_properties(${target} PROPERTIES PREFIX "" OUTPUT_NAME ${output_name}
                        LIBRARY_OUTPUT_DIRECTORY ${output_dir}
                        CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  target_compile_options(${target} PRIVATE $<$<CXX_COMPILER_ID:GNU>:-fno-gnu-unique>)
  target_link_options(${target} PRIVATE -Wl,--no-undefined)
endfunction()

robustness_fixture(robustness_faulty_world ${robustness_plugin_dir} faulty_world faulty_world.cpp)

# A plugin that needs a shared library the dynamic linker will not find: the library is built
# into a folder of its own and the plugin carries no run path to it.
add_library(robustness_dependency SHARED fixtures/dependency.cpp)
target_link_libraries(robustness_dependency PRIVATE imrl_warnings)
set_target_properties(robustness_dependency PROPERTIES OUTPUT_NAME imrl_robustness_dependency
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/dependency)
robustness_fixture(robustness_needs_dependency ${CMAKE_CURRENT_BINARY_DIR}/needs-dependency needs_dependency
                   needs_dependency.cpp)
target_link_libraries(robustness_needs_dependency PRIVATE robustness_dependency)
set_target_properties(robustness_needs_dependency PROPERTIES SKIP_BUILD_RPATH ON)

# Libraries whose static constructors misbehave, each into a folder of its own (see misbehaving.cpp),
# and one that is no plugin and aborts when loaded.
set(robustness_misbehaviours segfault abort throw exit sleep print entry_segfault)
set(robustness_misbehaving_dir ${CMAKE_CURRENT_BINARY_DIR}/misbehaving)
set(robustness_misbehaving_targets)
foreach(misbehaviour IN LISTS robustness_misbehaviours)
  robustness_fixture(robustness_misbehaving_${misbehaviour} ${robustness_misbehaving_dir} misbehaving_${misbehaviour}
                     misbehaving.cpp)
  target_compile_definitions(robustness_misbehaving_${misbehaviour} PRIVATE MISBEHAVIOUR="${misbehaviour}"
                             PLUGIN_ID="test/misbehaving-${misbehaviour}-v1")
  list(APPEND robustness_misbehaving_targets robustness_misbehaving_${misbehaviour})
endforeach()
robustness_fixture(robustness_not_a_plugin_aborts ${robustness_misbehaving_dir} not_a_plugin_aborts
                   not_a_plugin_aborts.cpp)
list(APPEND robustness_misbehaving_targets robustness_not_a_plugin_aborts)

set(robustness_definitions FAULTY_WORLD_PLUGIN="$<TARGET_FILE:robustness_faulty_world>"
                           NEEDS_DEPENDENCY_PLUGIN="$<TARGET_FILE:robustness_needs_dependency>")

# The runtime and registry, in this process: the store, sweeps with linked-in failing plugins,
# isolated runs (fork), bad plugin files.
add_executable(robustness_tests run_store_test.cpp sweep_test.cpp bad_plugin_files_test.cpp plugin_lifetime_test.cpp)
target_link_libraries(robustness_tests PRIVATE imrl::registry imrl_q_learning_impl imrl_count_novelty_impl
                      GTest::gtest GTest::gtest_main imrl_warnings)
# The record format is private to the runtime; the tests read records back with it.
target_include_directories(robustness_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/fixtures
                           ${PROJECT_SOURCE_DIR}/framework/runtime/src/run)
target_compile_definitions(robustness_tests PRIVATE ${robustness_definitions})
add_dependencies(robustness_tests robustness_faulty_world robustness_needs_dependency)
gtest_discover_tests(robustness_tests TEST_PREFIX "robustness." DISCOVERY_TIMEOUT 60)

# The real host: failing plugins in a sweep, kills and resumes, refusals, `imrl plugins`.
add_executable(robustness_host_tests host_test.cpp)
target_link_libraries(robustness_host_tests PRIVATE imrl::runtime GTest::gtest GTest::gtest_main imrl_warnings)
target_include_directories(robustness_host_tests PRIVATE ${PROJECT_SOURCE_DIR}/framework/runtime/src/run)
target_compile_definitions(robustness_host_tests PRIVATE ${robustness_definitions} IMRL_HOST="$<TARGET_FILE:imrl>")
add_dependencies(robustness_host_tests imrl robustness_faulty_world robustness_needs_dependency)
get_property(in_tree_plugins GLOBAL PROPERTY IMRL_IN_TREE_PLUGINS)
add_dependencies(robustness_host_tests ${in_tree_plugins})
gtest_discover_tests(robustness_host_tests TEST_PREFIX "robustness.host." DISCOVERY_TIMEOUT 60
                     PROPERTIES ENVIRONMENT "IMRL_PLUGIN_PATH=")

# The real host against libraries that misbehave when loaded: probed in a child process, listed
# with their reasons, cached.
add_executable(robustness_probe_tests probe_test.cpp)
target_link_libraries(robustness_probe_tests PRIVATE GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json
                      imrl_warnings)
target_compile_definitions(robustness_probe_tests PRIVATE FAULTY_WORLD_PLUGIN="$<TARGET_FILE:robustness_faulty_world>"
                           MISBEHAVING_PLUGIN_DIR="${robustness_misbehaving_dir}" IMRL_HOST="$<TARGET_FILE:imrl>")
add_dependencies(robustness_probe_tests imrl robustness_faulty_world ${robustness_misbehaving_targets} ${in_tree_plugins})
gtest_discover_tests(robustness_probe_tests TEST_PREFIX "robustness.probe." DISCOVERY_TIMEOUT 60
                     PROPERTIES ENVIRONMENT "IMRL_PLUGIN_PATH=")
