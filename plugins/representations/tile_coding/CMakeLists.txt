imrl_add_plugin(NAME tile_coding KIND representation ENTRY entry.cpp SOURCES tile_coding.cpp
                TESTS tests/tile_coding_test.cpp)
