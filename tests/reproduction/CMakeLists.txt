# The paper's experiment, end to end through the host: its files and figures, and its claims.
find_program(IMRL_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
foreach(mode short full)
  add_test(NAME reproduction.playworld_${mode}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_and_check.sh $<TARGET_FILE:imrl> ${IMRL_SYSTEM_PYTHON}
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/playworld-${mode} ${mode})
  set_tests_properties(reproduction.playworld_${mode} PROPERTIES ENVIRONMENT "IMRL_PLUGIN_PATH=" TIMEOUT 300)
endforeach()

# The comparisons docs/comparisons.md reports, run in full and checked.
foreach(name noisy-tv playroom)
  add_test(NAME reproduction.${name}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_comparison.sh $<TARGET_FILE:imrl> ${IMRL_SYSTEM_PYTHON}
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/${name} ${name})
  set_tests_properties(reproduction.${name} PROPERTIES ENVIRONMENT "IMRL_PLUGIN_PATH=" TIMEOUT 600)
endforeach()

# The claim docs/layered.md makes for the paper's agent over imrl/grid-v1 on the continuous playworld.
add_test(NAME reproduction.continuous_playworld
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_layered.sh $<TARGET_FILE:imrl> ${IMRL_SYSTEM_PYTHON}
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/continuous-playworld)
set_tests_properties(reproduction.continuous_playworld PROPERTIES ENVIRONMENT "IMRL_PLUGIN_PATH=" TIMEOUT 300)
