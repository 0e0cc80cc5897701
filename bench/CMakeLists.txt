# imrl-bench: the benchmarks of docs/performance.md (protocols in README.md). The paper's agent is
# measured both through the plugin libraries and linked in from the plugins' static libraries, so
# the cost of the plugin boundary is a ratio measured in one run.
add_executable(imrl_bench main.cpp benchmarks.cpp measure.cpp event_grid.cpp signals.cpp cluster.cpp continuous.cpp
                          layers.cpp minigrid_bench.cpp)
set_target_properties(imrl_bench PROPERTIES OUTPUT_NAME imrl-bench)
target_link_libraries(imrl_bench PRIVATE imrl::registry imrl::runtime imrl_playworld_impl imrl_options_impl
                      imrl_salient_novelty_impl imrl_continuous_playworld_impl imrl_grid_impl
                      imrl_tile_coding_impl imrl_growing_map_impl imrl_linear_q_lambda_impl imrl_minigrid_impl
                      CLI11::CLI11 imrl_warnings)
target_compile_definitions(imrl_bench PRIVATE IMRL_PLUGIN_RELDIR="${IMRL_PLUGIN_RELDIR}"
                           IMRL_BENCH_MANIFEST="${PROJECT_SOURCE_DIR}/manifests/playworld.json"
                           IMRL_BENCH_BUILD_TYPE="${CMAKE_BUILD_TYPE}"
                           IMRL_BENCH_PEERS="${CMAKE_CURRENT_SOURCE_DIR}/peers")
# It runs the imrl command and loads every in-tree plugin.
get_property(in_tree_plugins GLOBAL PROPERTY IMRL_IN_TREE_PLUGINS)
add_dependencies(imrl_bench imrl ${in_tree_plugins})

# CI runs every benchmark once at tiny sizes so that none can rot; no timing is asserted.
if(IMRL_BUILD_TESTS)
  add_test(NAME bench.smoke COMMAND imrl_bench --smoke)
  set_tests_properties(bench.smoke PROPERTIES TIMEOUT 120)
endif()

# The Python benchmarks (python_bench.py), smoke-tested the same way, where the package is built.
if(IMRL_BUILD_TESTS AND IMRL_WITH_PYTHON AND NOT CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  add_test(NAME bench.python_smoke COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/python_bench.py --smoke)
  set_tests_properties(bench.python_smoke PROPERTIES TIMEOUT 120
                       ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;IMRL_PLUGIN_PATH=")
endif()

# The results pipeline's benchmark (pipeline_bench.py: imrl run with its figures, imrl compare),
# smoke-tested the same way with Debian's python3, which the figure scripts run on.
if(IMRL_BUILD_TESTS AND EXISTS /usr/bin/python3)
  add_test(NAME bench.pipeline_smoke COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/pipeline_bench.py
                                             ${PROJECT_BINARY_DIR} --smoke)
  set_tests_properties(bench.pipeline_smoke PROPERTIES TIMEOUT 300)
endif()
