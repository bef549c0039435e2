#include "core/random.h"

#include <cmath>
#include <limits>

#include "core/error.h"

namespace fdb::core {

namespace {

// SplitMix64's finaliser (Steele, Lea, Flood 2014): a bijective, well-mixing 64-bit hash
uint64_t Mix(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// FNV-1a, 64-bit: a fixed, platform-independent hash of the purpose text
uint64_t Fnv1a(std::string_view s) {
  uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : s) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

constexpr double kTwoPi = 6.283185307179586476925286766559;

}  // namespace

uint64_t StreamKey(uint64_t seed, std::string_view purpose, uint64_t index) {
  // chained so that each input passes through a full mix before the next is folded in
  uint64_t k = Mix(seed);
  k = Mix(k ^ Fnv1a(purpose));
  return Mix(k ^ index);
}

Rng::Rng(uint64_t seed, std::string_view purpose, uint64_t index)
    : Rng(StreamKey(seed, purpose, index)) {}

Rng::Rng(uint64_t key) : engine_(key) {}

uint64_t Rng::NextU64() { return engine_(); }

double Rng::Uniform() {
  // the top 53 bits give every double in [0, 1) on a 2^-53 grid
  return static_cast<double>(NextU64() >> 11) * 0x1.0p-53;
}

// The multiply-adds are explicit fused ones: a compiler contracts lo + (hi - lo) * u into an FMA
// where the target has one (-march=native on any FMA CPU) and not elsewhere (a generic or
// sanitizer build), which changed the last bit of the sampled initial states between builds.
// std::fma rounds once on every build (in hardware or in libm), the same as the contracted
// native code that sampled the stored states.
double Rng::Uniform(double lo, double hi) { return std::fma(hi - lo, Uniform(), lo); }

double Rng::Normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  // Box-Muller; 1 - u keeps the log argument in (0, 1]
  const double u1 = 1.0 - Uniform();
  const double u2 = Uniform();
  const double r = std::sqrt(-2.0 * std::log(u1));
  spare_ = r * std::sin(kTwoPi * u2);
  has_spare_ = true;
  return r * std::cos(kTwoPi * u2);
}

double Rng::Normal(double mean, double stddev) { return std::fma(stddev, Normal(), mean); }

int Rng::UniformInt(int lo, int hi) {
  FDB_CHECK_MSG(lo <= hi, "UniformInt(" + std::to_string(lo) + ", " + std::to_string(hi) + ")");
  const uint64_t range = static_cast<uint64_t>(static_cast<int64_t>(hi) - lo) + 1;
  // reject the lowest 2^64 mod range values so that x % range is exactly uniform
  const uint64_t threshold = (0 - range) % range;
  uint64_t x = NextU64();
  while (x < threshold) x = NextU64();
  return static_cast<int>(static_cast<int64_t>(lo) + static_cast<int64_t>(x % range));
}

bool Rng::Bernoulli(double p) { return Uniform() < p; }

}  // namespace fdb::core
