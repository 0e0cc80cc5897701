# The `imrl` Python package: a pure-Python layer (python/imrl/) over the extension module _imrl
# (python/src/), assembled in <build>/python/imrl so that PYTHONPATH=<build>/python imports it, and
# installed where the interpreter it was built for finds it.
set(package_dir ${PROJECT_BINARY_DIR}/python/imrl)

pybind11_add_module(imrl_python_module MODULE src/module.cpp src/world.cpp src/json_convert.cpp)
target_link_libraries(imrl_python_module PRIVATE imrl::registry imrl::runtime imrl_warnings)
set_target_properties(imrl_python_module PROPERTIES OUTPUT_NAME _imrl LIBRARY_OUTPUT_DIRECTORY ${package_dir})

# The package finds the host and the built-in plugins through _locations.py: absolute in the build
# tree, relative to the package's own folder once installed.
if(NOT DEFINED IMRL_PYTHON_INSTALL_DIR)
  set(IMRL_PYTHON_INSTALL_DIR lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages
      CACHE STRING "Where cmake --install puts the imrl Python package, relative to the prefix")
endif()
set(IMRL_LOCATIONS_ROOT "\"\"")
set(IMRL_LOCATIONS_HOST "${PROJECT_BINARY_DIR}/bin/imrl")
set(IMRL_LOCATIONS_PLUGINS "${IMRL_PLUGIN_OUTPUT_DIR}")
configure_file(imrl/_locations.py.in ${package_dir}/_locations.py @ONLY)
cmake_path(SET install_package "/${IMRL_PYTHON_INSTALL_DIR}/imrl")
cmake_path(SET install_bin "/${CMAKE_INSTALL_BINDIR}")
cmake_path(SET install_plugins "/${IMRL_PLUGIN_RELDIR}")
cmake_path(RELATIVE_PATH install_bin BASE_DIRECTORY ${install_package} OUTPUT_VARIABLE bin_rel)
cmake_path(RELATIVE_PATH install_plugins BASE_DIRECTORY ${install_package} OUTPUT_VARIABLE plugins_rel)
set(IMRL_LOCATIONS_ROOT "os.path.dirname(os.path.abspath(__file__))")
set(IMRL_LOCATIONS_HOST "${bin_rel}/imrl")
set(IMRL_LOCATIONS_PLUGINS "${plugins_rel}")
configure_file(imrl/_locations.py.in ${PROJECT_BINARY_DIR}/python/install/_locations.py @ONLY)

file(GLOB package_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/imrl/*.py)
set(package_copies)
foreach(source IN LISTS package_sources)
  cmake_path(GET source FILENAME name)
  add_custom_command(OUTPUT ${package_dir}/${name} COMMAND ${CMAKE_COMMAND} -E copy ${source} ${package_dir}/${name}
                     DEPENDS ${source} VERBATIM)
  list(APPEND package_copies ${package_dir}/${name})
endforeach()
add_custom_target(imrl_python_package ALL DEPENDS ${package_copies})
add_dependencies(imrl_python_package imrl_python_module imrl)

install(TARGETS imrl_python_module LIBRARY DESTINATION ${IMRL_PYTHON_INSTALL_DIR}/imrl)
install(FILES ${package_sources} ${PROJECT_BINARY_DIR}/python/install/_locations.py
        DESTINATION ${IMRL_PYTHON_INSTALL_DIR}/imrl)
