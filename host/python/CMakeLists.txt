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

# imrl_option_use.py (option use from the learner's reports) is imported by both scripts.
set(imrl_option_use_source ${CMAKE_CURRENT_SOURCE_DIR}/imrl_option_use.py)
set(imrl_option_use_built ${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_DATADIR}/imrl/imrl_option_use.py)
add_custom_command(OUTPUT ${imrl_option_use_built}
                   COMMAND ${CMAKE_COMMAND} -E copy ${imrl_option_use_source} ${imrl_option_use_built}
                   DEPENDS ${imrl_option_use_source}
                   COMMENT "Copying imrl_option_use.py to ${CMAKE_INSTALL_DATADIR}/imrl"
                   VERBATIM)
add_custom_target(imrl_option_use_script ALL DEPENDS ${imrl_option_use_built})
add_dependencies(imrl_plot_script imrl_option_use_script)
install(FILES imrl_option_use.py DESTINATION ${CMAKE_INSTALL_DATADIR}/imrl)
