#include "grid.hpp"

IMRL_PLUGIN(imrl::grid::descriptor())
