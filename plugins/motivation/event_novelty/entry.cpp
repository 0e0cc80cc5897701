#include "event_novelty.hpp"

IMRL_PLUGIN(imrl::event_novelty::descriptor())
