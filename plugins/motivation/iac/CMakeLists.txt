imrl_add_plugin(NAME iac KIND motivation ENTRY entry.cpp SOURCES iac.cpp LIBRARIES imrl::nn TESTS tests/iac_test.cpp)
