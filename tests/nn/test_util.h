// Helpers shared by the nn tests.
#pragma once

#include <cstdint>

#include "core/random.h"
#include "nn/params.h"

namespace fdb::nn::testutil {

// the finite-difference gradient checks' tolerance (relative, in float)
constexpr double kTol = 1e-2;

// an r x c matrix of N(0, scale^2) entries, column by column from the named random stream
inline Mat RandomMat(int64_t r, int64_t c, uint64_t seed, float scale = 1.f, const char* stream = "test-mat") {
  core::Rng rng(seed, stream);
  Mat m(r, c);
  for (int64_t j = 0; j < c; ++j)
    for (int64_t i = 0; i < r; ++i) m(i, j) = float(rng.Normal()) * scale;
  return m;
}

}  // namespace fdb::nn::testutil
