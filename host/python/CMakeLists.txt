# imrl_plot.py redraws the paper's figures from a run directory. The host runs it as
# <bin>/../${CMAKE_INSTALL_DATADIR}/imrl/imrl_plot.py (share/imrl by default), so the build tree
# holds a copy at that same place.
set(imrl_plot_source ${CMAKE_CURRENT_SOURCE_DIR}/imrl_plot.py)
set(imrl_plot_built ${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_DATADIR}/imrl/imrl_plot.py)
add_custom_command(OUTPUT ${imrl_plot_built}
                   COMMAND ${CMAKE_COMMAND} -E copy ${imrl_plot_source} ${imrl_plot_built}
                   DEPENDS ${imrl_plot_source}
                   COMMENT "Copying imrl_plot.py to ${CMAKE_INSTALL_DATADIR}/imrl"
                   VERBATIM)
add_custom_target(imrl_plot_script ALL DEPENDS ${imrl_plot_built})
install(PROGRAMS imrl_plot.py DESTINATION ${CMAKE_INSTALL_DATADIR}/imrl)

# imrl_compare.py compares a run directory's variants over seeds; it imports imrl_plot.py, so the
# two always sit in the same folder.
set(imrl_compare_source ${CMAKE_CURRENT_SOURCE_DIR}/imrl_compare.py)
set(imrl_compare_built ${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_DATADIR}/imrl/imrl_compare.py)
add_custom_command(OUTPUT ${imrl_compare_built}
                   COMMAND ${CMAKE_COMMAND} -E copy ${imrl_compare_source} ${imrl_compare_built}
                   DEPENDS ${imrl_compare_source}
                   COMMENT "Copying imrl_compare.py to ${CMAKE_INSTALL_DATADIR}/imrl"
                   VERBATIM)
add_custom_target(imrl_compare_script ALL DEPENDS ${imrl_compare_built})
add_dependencies(imrl_compare_script imrl_plot_script)
install(PROGRAMS imrl_compare.py DESTINATION ${CMAKE_INSTALL_DATADIR}/imrl)

# Modules the scripts import, beside them: imrl_results.py (the run directory's readers, for
# all), imrl_option_use.py (option use from the learner's reports, for both) and
# imrl_sensitivity.py (how a sweep's metrics move with its parameters, for imrl_compare.py).
foreach(module imrl_results imrl_option_use imrl_sensitivity)
  set(module_source ${CMAKE_CURRENT_SOURCE_DIR}/${module}.py)
  set(module_built ${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_DATADIR}/imrl/${module}.py)
  add_custom_command(OUTPUT ${module_built}
                     COMMAND ${CMAKE_COMMAND} -E copy ${module_source} ${module_built}
                     DEPENDS ${module_source}
                     COMMENT "Copying ${module}.py to ${CMAKE_INSTALL_DATADIR}/imrl"
                     VERBATIM)
  add_custom_target(${module}_script ALL DEPENDS ${module_built})
  install(FILES ${module}.py DESTINATION ${CMAKE_INSTALL_DATADIR}/imrl)
endforeach()
add_dependencies(imrl_plot_script imrl_results_script imrl_option_use_script)
add_dependencies(imrl_compare_script imrl_option_use_script imrl_sensitivity_script)
