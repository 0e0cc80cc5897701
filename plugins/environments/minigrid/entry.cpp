#include "minigrid.hpp"

IMRL_PLUGIN(imrl::minigrid::descriptor())
