imrl_add_plugin(NAME grid KIND representation ENTRY entry.cpp SOURCES grid.cpp TESTS tests/grid_test.cpp)
