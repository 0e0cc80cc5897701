#include "hash_count.hpp"

IMRL_PLUGIN(imrl::hash_count::descriptor())
