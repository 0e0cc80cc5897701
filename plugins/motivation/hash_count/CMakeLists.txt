imrl_add_plugin(NAME hash_count KIND motivation ENTRY entry.cpp SOURCES hash_count.cpp LIBRARIES imrl::nn
                TESTS tests/hash_count_test.cpp)
