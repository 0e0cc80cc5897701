imrl_add_plugin(NAME linear_q_lambda KIND learner ENTRY entry.cpp SOURCES linear_q_lambda.cpp
                LIBRARIES Eigen3::Eigen TESTS tests/linear_q_lambda_test.cpp)
