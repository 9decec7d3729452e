#pragma once
// What the harnesses share: an invariant check that aborts (libFuzzer then keeps the input as
// a crash) instead of an assert that a Release build would drop.

#include <cstdio>
#include <cstdlib>

#define GS_FUZZ_CHECK(cond)                                                             \
  do {                                                                                  \
    if (!(cond)) {                                                                      \
      std::fprintf(stderr, "%s:%d: invariant failed: %s\n", __FILE__, __LINE__, #cond); \
      std::abort();                                                                     \
    }                                                                                   \
  } while (0)
