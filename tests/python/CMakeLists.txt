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

# Layers that no in-tree plugin is (one yielding dense features, one reading what no world yields),
# built as imrl_add_plugin builds a plugin (hidden visibility, no undefined symbols) into a folder
# of their own, which python.representations alone searches.
set(python_fixture_dir ${CMAKE_CURRENT_BINARY_DIR}/fixtures)
set(python_fixtures)
foreach(name IN ITEMS unit_scale reads_sparse)
  set(target python_fixture_${name})
  add_library(${target} MODULE fixtures/${name}.cpp)
  target_link_libraries(${target} PRIVATE imrl::sdk imrl_warnings)
  set_target_properties(${target} PROPERTIES PREFIX "" OUTPUT_NAME ${name} LIBRARY_OUTPUT_DIRECTORY ${python_fixture_dir}
                        CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  target_link_options(${target} PRIVATE -Wl,--no-undefined)
endforeach()

foreach(group IN ITEMS worlds representations runs signals minigrid)
  set(plugin_path "")
  if(group STREQUAL "representations")
    set(plugin_path ${python_fixture_dir})
  endif()
  add_test(NAME python.${group}
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_${group}.py)
  set_tests_properties(python.${group} PROPERTIES TIMEOUT 300
                       ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;IMRL_PLUGIN_PATH=${plugin_path};IMRL_SOURCE_DIR=${PROJECT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1")
endforeach()
