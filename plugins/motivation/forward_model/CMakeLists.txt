imrl_add_plugin(NAME forward_model KIND motivation ENTRY entry.cpp SOURCES forward_model.cpp LIBRARIES imrl::nn
                TESTS tests/forward_model_test.cpp)
