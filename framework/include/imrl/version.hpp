#pragma once

/// The one place the project's version and the plugin ABI version live; CMake reads both.
#define IMRL_VERSION_MAJOR 0
#define IMRL_VERSION_MINOR 1
#define IMRL_VERSION_PATCH 0

/// A plugin built against ABI major M loads only in a host of ABI major M; a host of minor n loads
/// plugins of minor <= n. Minors add trailing descriptor fields, optional capabilities and trailing
/// fields of the structs the host passes by reference; the host translates what an older minor laid
/// out otherwise (1.1 added observation::active, which moved the fields of transition and
/// step_result: a 1.0 plugin is called through adapters that keep its layouts).
#define IMRL_ABI_MAJOR 1
#define IMRL_ABI_MINOR 1

#define IMRL_STRINGIFY_DETAIL(x) #x
#define IMRL_STRINGIFY(x) IMRL_STRINGIFY_DETAIL(x)
#define IMRL_VERSION_STRING                                                                        \
  IMRL_STRINGIFY(IMRL_VERSION_MAJOR)                                                               \
  "." IMRL_STRINGIFY(IMRL_VERSION_MINOR) "." IMRL_STRINGIFY(IMRL_VERSION_PATCH)
