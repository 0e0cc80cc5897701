# imrl_plot.py, run by Debian's python3, which brings matplotlib and numpy as system packages
# (python3-matplotlib, python3-numpy); another python3 on PATH may lack them.
find_program(IMRL_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT IMRL_SYSTEM_PYTHON)
  # The tests are still added, and fail naming the missing interpreter.
  message(WARNING "no python3 in /usr/bin: the plot tests will fail (install python3-matplotlib "
                  "and python3-numpy)")
endif()

foreach(group IN ITEMS figures errors output_errors internals start_on_stdin host_data)
  add_test(NAME plot.${group}
           COMMAND ${IMRL_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/plot_test.py
                   ${PROJECT_SOURCE_DIR}/host/python/imrl_plot.py ${group}_test)
  # host_data runs the host on the in-tree plugins alone.
  set_tests_properties(plot.${group} PROPERTIES TIMEOUT 300
                       ENVIRONMENT "IMRL_HOST=$<TARGET_FILE:imrl>;IMRL_PLUGIN_PATH=")
endforeach()
