# The paper's experiment, end to end through the host: its files and figures, and its claims.
find_program(IMRL_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
foreach(mode short full)
  add_test(NAME reproduction.playworld_${mode}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_and_check.sh $<TARGET_FILE:imrl> ${IMRL_SYSTEM_PYTHON}
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/playworld-${mode} ${mode})
  set_tests_properties(reproduction.playworld_${mode} PROPERTIES ENVIRONMENT "IMRL_PLUGIN_PATH=" TIMEOUT 300)
endforeach()

# The comparisons docs/comparisons.md reports, run in full (20 seeds at the manifest's length) and checked. The playroom's ablations of
# the options learner (docs/reproduction.md) would triple its time: its check runs the variants
# it checks, and their unit tests cover the ablations.
set(comparison_variants_noisy-tv "")
set(comparison_variants_playroom intrinsic extrinsic-only extrinsic-only-q-lambda)
# The feature-space comparisons: the variants their checks read, and the baseline.
set(comparison_variants_noisy-tv-features none forward-model rnd learning-progress)
set(comparison_variants_explore-features extrinsic-only forward-model learning-progress)
# Tasks after play (docs/reproduction.md): every variant.
set(comparison_variants_transfer "")
set(comparison_variants_transfer-playroom "")
foreach(name noisy-tv playroom noisy-tv-features explore-features transfer transfer-playroom)
  add_test(NAME reproduction.${name}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_comparison.sh $<TARGET_FILE:imrl> ${IMRL_SYSTEM_PYTHON}
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/${name} ${name} ${comparison_variants_${name}})
  set_tests_properties(reproduction.${name} PROPERTIES ENVIRONMENT "IMRL_PLUGIN_PATH=" TIMEOUT 600)
endforeach()

# The short form of the tau x gamma sweep docs/reproduction.md reports: every point, 2 seeds.
add_test(NAME reproduction.sensitivity_short
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_sensitivity.sh $<TARGET_FILE:imrl> ${IMRL_SYSTEM_PYTHON}
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/sensitivity-short)
set_tests_properties(reproduction.sensitivity_short PROPERTIES ENVIRONMENT "IMRL_PLUGIN_PATH=" TIMEOUT 600)

# The claim docs/layered.md makes for the paper's agent over imrl/grid-v1 on the continuous playworld.
add_test(NAME reproduction.continuous_playworld
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_layered.sh $<TARGET_FILE:imrl> ${IMRL_SYSTEM_PYTHON}
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/continuous-playworld)
set_tests_properties(reproduction.continuous_playworld PROPERTIES ENVIRONMENT "IMRL_PLUGIN_PATH=" TIMEOUT 300)

# The feature-space signals' numbers: the same bits whatever --jobs is, and the same committed
# digests in every build (the Release build with g++, the sanitizer build with clang).
add_test(NAME reproduction.feature_bits
         COMMAND ${IMRL_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_feature_bits.py $<TARGET_FILE:imrl>
                 ${CMAKE_CURRENT_BINARY_DIR}/feature-bits ${CMAKE_CURRENT_SOURCE_DIR}/feature-bits.sha256)
set_tests_properties(reproduction.feature_bits PROPERTIES ENVIRONMENT "IMRL_PLUGIN_PATH=" TIMEOUT 300)
