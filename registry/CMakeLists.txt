# imrl_registry: finds plugin libraries on a search path and resolves ids (implements
# imrl::runtime::plugin_resolver).
file(GLOB registry_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(registry_sources)
  add_library(imrl_registry STATIC ${registry_sources})
  add_library(imrl::registry ALIAS imrl_registry)
  set_target_properties(imrl_registry PROPERTIES EXPORT_NAME registry UNITY_BUILD ${IMRL_UNITY_BUILD}
                        UNITY_BUILD_BATCH_SIZE ${IMRL_UNITY_BATCH})
  target_compile_options(imrl_registry PRIVATE ${imrl_off_loop_options})
  target_include_directories(imrl_registry PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(imrl_registry PUBLIC imrl::runtime PRIVATE $<BUILD_INTERFACE:imrl_warnings>)
  # Installed for the conformance library (imrl::conformance), which out-of-tree plugin tests link.
  install(TARGETS imrl_registry EXPORT imrl-targets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY include/imrl DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endif()
