#include "rnd.hpp"

IMRL_PLUGIN(imrl::rnd::descriptor())
