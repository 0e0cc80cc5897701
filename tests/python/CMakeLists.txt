# The Python package and imrl/python-v1, tested with pytest by Debian's python3 (python3-pytest),
# against this build: the package from <build>/python, the host and the in-tree plugins alone.
if(NOT IMRL_WITH_PYTHON)
  return()
endif()
# An extension module built with sanitizers cannot load into an interpreter built without them.
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  return()
endif()
get_property(in_tree_plugins GLOBAL PROPERTY IMRL_IN_TREE_PLUGINS)
foreach(group IN ITEMS worlds runs signals)
  add_test(NAME python.${group}
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_${group}.py)
  set_tests_properties(python.${group} PROPERTIES TIMEOUT 300
                       ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;IMRL_PLUGIN_PATH=;IMRL_SOURCE_DIR=${PROJECT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1")
endforeach()
