imrl_add_plugin(NAME event_novelty KIND motivation ENTRY entry.cpp SOURCES event_novelty.cpp
                TESTS tests/event_novelty_test.cpp)
