#include "forward_model.hpp"

IMRL_PLUGIN(imrl::forward_model::descriptor())
