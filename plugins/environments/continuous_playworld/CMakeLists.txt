imrl_add_plugin(NAME continuous_playworld KIND environment ENTRY entry.cpp SOURCES continuous_playworld.cpp
                TESTS tests/continuous_playworld_test.cpp)
