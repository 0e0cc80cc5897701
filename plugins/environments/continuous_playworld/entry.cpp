#include "continuous_playworld.hpp"

IMRL_PLUGIN(imrl::continuous_playworld::descriptor())
