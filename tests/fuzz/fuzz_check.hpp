#pragma once
// An invariant a fuzz target asserts. A violation prints what broke and aborts, which both
// libFuzzer (it saves the input as a crash) and the corpus replay (the CTest fails) notice.
// Not assert(): it must hold in release builds too, where NDEBUG is set.

#include <cstdio>
#include <cstdlib>

#define RIMU_FUZZ_CHECK(condition, ...)                                                      \
  do {                                                                                       \
    if (!(condition)) {                                                                      \
      std::fprintf(stderr, "%s:%d: invariant broken: %s: ", __FILE__, __LINE__, #condition); \
      std::fprintf(stderr, __VA_ARGS__);                                                     \
      std::fputc('\n', stderr);                                                              \
      std::abort();                                                                          \
    }                                                                                        \
  } while (false)
