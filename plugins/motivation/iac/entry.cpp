#include "iac.hpp"

IMRL_PLUGIN(imrl::iac::descriptor())
