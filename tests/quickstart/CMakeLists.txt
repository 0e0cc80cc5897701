# The quick start's paper job configures a build of what the paper's experiment runs, no tests.
add_test(NAME quickstart.paper_builds_no_tests
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/paper_builds_no_tests.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(quickstart.paper_builds_no_tests PROPERTIES TIMEOUT 300)
