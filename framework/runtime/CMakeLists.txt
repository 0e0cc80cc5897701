# libimrl, used by the host, in rooms that depend downwards only:
#   src/cluster/     shards, gathering and status of a sweep split between processes, Slurm scripts
#   src/run/         the runner, evaluation, isolation, result files and the run store
#   src/experiment/  the manifest, its checks, JSON positions and signal combination
#   src/plugins/     loading plugin libraries, ELF checks, file hashes
file(GLOB runtime_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*/*.cpp)
add_library(imrl_runtime STATIC ${runtime_sources})
add_library(imrl::runtime ALIAS imrl_runtime)
set_target_properties(imrl_runtime PROPERTIES EXPORT_NAME runtime UNITY_BUILD ${IMRL_UNITY_BUILD}
                      UNITY_BUILD_BATCH_SIZE ${IMRL_UNITY_BATCH})
target_include_directories(imrl_runtime PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                               $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(imrl_runtime PUBLIC imrl::sdk fmt::fmt Threads::Threads ${CMAKE_DL_LIBS}
                      PRIVATE ZLIB::ZLIB $<BUILD_INTERFACE:imrl_warnings>)
# Installed for the conformance library (imrl::conformance), which out-of-tree plugin tests link.
install(TARGETS imrl_runtime EXPORT imrl-targets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/imrl DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
