#pragma once

/// The one place the project's version and the plugin ABI version live; CMake reads both.
#define IMRL_VERSION_MAJOR 0
#define IMRL_VERSION_MINOR 1
#define IMRL_VERSION_PATCH 0

/// A plugin built against ABI major M loads only in a host of ABI major M; a host of minor n loads
/// plugins of minor <= n (minors only add trailing descriptor fields or optional capabilities).
#define IMRL_ABI_MAJOR 1
#define IMRL_ABI_MINOR 0

#define IMRL_STRINGIFY_DETAIL(x) #x
#define IMRL_STRINGIFY(x) IMRL_STRINGIFY_DETAIL(x)
#define IMRL_VERSION_STRING                                                                        \
  IMRL_STRINGIFY(IMRL_VERSION_MAJOR)                                                               \
  "." IMRL_STRINGIFY(IMRL_VERSION_MINOR) "." IMRL_STRINGIFY(IMRL_VERSION_PATCH)
