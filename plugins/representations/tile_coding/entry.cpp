#include "tile_coding.hpp"

IMRL_PLUGIN(imrl::tile_coding::descriptor())
