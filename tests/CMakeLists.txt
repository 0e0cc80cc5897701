# Each folder below tests/ with a CMakeLists.txt is one group of tests (plugin tests live with
# their plugins, under plugins/<kind>/<name>/tests).
file(GLOB test_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT test_dirs)
# The conformance suite is a library the host links: the top level adds it, before the host.
list(REMOVE_ITEM test_dirs ${CMAKE_CURRENT_SOURCE_DIR}/conformance)
foreach(dir IN LISTS test_dirs)
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
