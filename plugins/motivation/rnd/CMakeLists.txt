imrl_add_plugin(NAME rnd KIND motivation ENTRY entry.cpp SOURCES rnd.cpp LIBRARIES imrl::nn
                TESTS tests/rnd_test.cpp)
