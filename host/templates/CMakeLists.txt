# The plugin skeletons `imrl new` writes: common/ (build, conformance test) and one folder per
# kind. The host reads them from <bin>/../${CMAKE_INSTALL_DATADIR}/imrl/templates, so the build
# tree holds a copy at that same place.
file(GLOB_RECURSE template_files CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
     ${CMAKE_CURRENT_SOURCE_DIR}/*.in)
set(built_templates)
foreach(file IN LISTS template_files)
  set(built ${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_DATADIR}/imrl/templates/${file})
  add_custom_command(OUTPUT ${built}
                     COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/${file} ${built}
                     DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${file}
                     VERBATIM)
  list(APPEND built_templates ${built})
  get_filename_component(folder ${file} DIRECTORY)
  install(FILES ${file} DESTINATION ${CMAKE_INSTALL_DATADIR}/imrl/templates/${folder})
endforeach()
add_custom_target(imrl_templates ALL DEPENDS ${built_templates} COMMENT "Copying the plugin templates")
