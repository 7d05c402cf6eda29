#pragma once
// Shared by the fuzz targets: an invariant that must hold for every input. A violation is a
// finding, so it aborts (libFuzzer saves the input; the replay test fails) instead of throwing,
// which a target's own catch clause could swallow.

#include <cstdio>
#include <cstdlib>

#define HVSS_FUZZ_CHECK(cond)                                                                \
  do {                                                                                       \
    if (!(cond)) {                                                                           \
      std::fprintf(stderr, "%s:%d: fuzz invariant failed: %s\n", __FILE__, __LINE__, #cond); \
      std::abort();                                                                          \
    }                                                                                        \
  } while (false)
