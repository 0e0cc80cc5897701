#include "growing_map.hpp"

IMRL_PLUGIN(imrl::growing_map::descriptor())
