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

# imrl_sensitivity.py, imported by imrl_compare.py, reports how a sweep's metrics move with its
# parameters; it sits beside it too.
set(imrl_sensitivity_source ${CMAKE_CURRENT_SOURCE_DIR}/imrl_sensitivity.py)
set(imrl_sensitivity_built ${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_DATADIR}/imrl/imrl_sensitivity.py)
add_custom_command(OUTPUT ${imrl_sensitivity_built}
                   COMMAND ${CMAKE_COMMAND} -E copy ${imrl_sensitivity_source} ${imrl_sensitivity_built}
                   DEPENDS ${imrl_sensitivity_source}
                   COMMENT "Copying imrl_sensitivity.py to ${CMAKE_INSTALL_DATADIR}/imrl"
                   VERBATIM)
add_custom_target(imrl_sensitivity_script ALL DEPENDS ${imrl_sensitivity_built})
add_dependencies(imrl_compare_script imrl_sensitivity_script)
install(FILES imrl_sensitivity.py DESTINATION ${CMAKE_INSTALL_DATADIR}/imrl)
