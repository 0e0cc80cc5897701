# imrl_compare.py and `imrl compare`, run by Debian's python3, which brings numpy and matplotlib as
# system packages (python3-numpy, python3-matplotlib); another python3 on PATH may lack them.
find_program(IMRL_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT IMRL_SYSTEM_PYTHON)
  # The tests are still added, and fail naming the missing interpreter.
  message(WARNING "no python3 in /usr/bin: the compare tests will fail (install python3-matplotlib "
                  "and python3-numpy)")
endif()

foreach(group IN ITEMS statistics metrics outputs option_use errors phases host)
  add_test(NAME compare.${group}
           COMMAND ${IMRL_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/compare_test.py
                   ${PROJECT_SOURCE_DIR}/host/python/imrl_compare.py $<TARGET_FILE:imrl> ${group}_test)
  # The host finds only the in-tree plugins, whatever the environment says.
  set_tests_properties(compare.${group} PROPERTIES TIMEOUT 600 ENVIRONMENT "IMRL_PLUGIN_PATH=")
endforeach()

# The sensitivity section of a swept run directory's comparison (imrl_sensitivity.py).
add_test(NAME compare.sensitivity
         COMMAND ${IMRL_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/sensitivity_test.py
                 ${PROJECT_SOURCE_DIR}/host/python/imrl_compare.py)
set_tests_properties(compare.sensitivity PROPERTIES TIMEOUT 600)
