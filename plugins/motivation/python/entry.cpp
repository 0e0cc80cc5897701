#include "python_signal.hpp"

IMRL_PLUGIN(imrl::python_signal::descriptor())
