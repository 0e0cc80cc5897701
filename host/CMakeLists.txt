# The `imrl` command. It wires the registry into the runtime and holds little logic of its own.
find_package(Git QUIET)
set(IMRL_GIT_COMMIT "unknown")
if(GIT_FOUND AND EXISTS ${PROJECT_SOURCE_DIR}/.git)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                  OUTPUT_VARIABLE IMRL_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
endif()
configure_file(build_info.hpp.in ${PROJECT_BINARY_DIR}/generated/imrl_build_info.hpp @ONLY)

file(GLOB host_commands CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/commands/*.cpp)
add_executable(imrl main.cpp host.cpp ${host_commands})
target_include_directories(imrl PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(imrl PRIVATE imrl::conformance_suite imrl::registry imrl::runtime CLI11::CLI11 imrl_warnings)
set_target_properties(imrl PROPERTIES UNITY_BUILD ${IMRL_UNITY_BUILD} UNITY_BUILD_BATCH_SIZE ${IMRL_UNITY_BATCH})
target_compile_options(imrl PRIVATE ${imrl_off_loop_options})
target_compile_definitions(imrl PRIVATE IMRL_PLUGIN_RELDIR="${IMRL_PLUGIN_RELDIR}"
                           IMRL_DATA_RELDIR="${CMAKE_INSTALL_DATADIR}/imrl")
# Exported as imrl::imrl, so that imrl_add_plugin can register `imrl check` as a plugin's test.
install(TARGETS imrl EXPORT imrl-targets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

add_subdirectory(python)
add_subdirectory(templates)
