#include "episodic_novelty.hpp"

IMRL_PLUGIN(imrl::episodic_novelty::descriptor())
