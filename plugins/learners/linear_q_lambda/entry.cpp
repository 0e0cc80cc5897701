#include "linear_q_lambda.hpp"

IMRL_PLUGIN(imrl::linear_q_lambda::descriptor())
