imrl_add_plugin(NAME episodic_novelty KIND motivation ENTRY entry.cpp SOURCES episodic_novelty.cpp
                LIBRARIES imrl::nn TESTS tests/episodic_novelty_test.cpp)
