# Every public SDK header compiles on its own (a plugin author includes any one of them first).
file(GLOB_RECURSE sdk_headers CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR}/framework/include
     ${PROJECT_SOURCE_DIR}/framework/include/imrl/*.hpp)
set(header_sources)
foreach(header IN LISTS sdk_headers)
  string(MAKE_C_IDENTIFIER ${header} name)
  set(source ${CMAKE_CURRENT_BINARY_DIR}/include_${name}.cpp)
  file(CONFIGURE OUTPUT ${source} CONTENT "#include <${header}>\n#include <${header}> // include guard\n")
  list(APPEND header_sources ${source})
endforeach()
add_library(imrl_sdk_headers_compile_alone OBJECT ${header_sources})
target_link_libraries(imrl_sdk_headers_compile_alone PRIVATE imrl::nn imrl_warnings)

add_executable(imrl_sdk_tests sdk_test.cpp)
target_link_libraries(imrl_sdk_tests PRIVATE imrl::sdk GTest::gtest GTest::gtest_main imrl_warnings)

add_executable(imrl_nn_tests nn_test.cpp)
target_link_libraries(imrl_nn_tests PRIVATE imrl::nn GTest::gtest GTest::gtest_main imrl_warnings)
gtest_discover_tests(imrl_nn_tests TEST_PREFIX "nn." DISCOVERY_TIMEOUT 60)
gtest_discover_tests(imrl_sdk_tests TEST_PREFIX "sdk." DISCOVERY_TIMEOUT 60)
