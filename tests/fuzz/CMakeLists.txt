# The manifest fuzz target (libFuzzer, clang only: built in the sanitizer build) and the replay of
# its saved inputs through the same checks (every build).
set(fuzz_plugins imrl_gridworld_impl imrl_playworld_impl imrl_playroom_impl imrl_distractor_impl
                 imrl_q_learning_impl imrl_q_lambda_impl imrl_options_impl imrl_count_novelty_impl
                 imrl_salient_novelty_impl imrl_surprise_impl imrl_learning_progress_impl imrl_none_impl
                 imrl_continuous_playworld_impl imrl_linear_q_lambda_impl imrl_grid_impl imrl_tile_coding_impl
                 imrl_growing_map_impl imrl_event_novelty_impl imrl_rnd_impl imrl_forward_model_impl imrl_iac_impl
                 imrl_episodic_novelty_impl imrl_hash_count_impl imrl_minigrid_impl)
set(fuzz_definitions IMRL_FUZZ_REGRESSIONS="${CMAKE_CURRENT_SOURCE_DIR}/regressions"
                     IMRL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(fuzz_regression_tests regression_test.cpp)
target_link_libraries(fuzz_regression_tests PRIVATE imrl::runtime ${fuzz_plugins} GTest::gtest GTest::gtest_main
                      imrl_warnings)
target_compile_definitions(fuzz_regression_tests PRIVATE ${fuzz_definitions})
gtest_discover_tests(fuzz_regression_tests TEST_PREFIX "fuzz." DISCOVERY_TIMEOUT 60)

if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  # The runtime's sources compiled once more, with libFuzzer's coverage instrumentation, so the
  # fuzzer sees the branches of the code it explores (imrl_runtime itself is not instrumented).
  get_target_property(fuzz_runtime_sources imrl_runtime IMRL_SOURCES)
  add_executable(imrl_manifest_fuzz manifest_fuzz.cpp ${fuzz_runtime_sources})
  target_include_directories(imrl_manifest_fuzz PRIVATE $<TARGET_PROPERTY:imrl_runtime,INCLUDE_DIRECTORIES>)
  target_link_libraries(imrl_manifest_fuzz PRIVATE imrl::sdk fmt::fmt ZLIB::ZLIB Threads::Threads ${CMAKE_DL_LIBS}
                        ${fuzz_plugins} imrl_warnings)
  target_compile_options(imrl_manifest_fuzz PRIVATE -fsanitize=fuzzer)
  # libFuzzer brings libstdc++ in before a shared sanitizer runtime, which ASan refuses; the target
  # loads no plugin, so the static runtime serves it.
  target_link_options(imrl_manifest_fuzz PRIVATE -fsanitize=fuzzer -static-libsan)
endif()
