imrl_add_plugin(NAME growing_map KIND representation ENTRY entry.cpp SOURCES growing_map.cpp
                TESTS tests/growing_map_test.cpp)
