// Seeded random streams: every random draw comes from a stream derived from
// (seed, purpose, index), so results do not depend on thread count or scheduling.
#pragma once

#include <cstdint>
#include <random>
#include <string_view>

namespace fdb::core {

// SplitMix64-style mixing of (seed, hash(purpose), index) into one 64-bit stream key.
uint64_t StreamKey(uint64_t seed, std::string_view purpose, uint64_t index = 0);

// A self-contained generator (std::mt19937_64 seeded from the stream key) with the few
// distributions the project needs. Distribution results are the same on every platform
// (no std:: distributions, whose outputs are implementation-defined).
class Rng {
 public:
  Rng(uint64_t seed, std::string_view purpose, uint64_t index = 0);
  explicit Rng(uint64_t key);
  uint64_t NextU64();
  double Uniform();                       // [0, 1)
  double Uniform(double lo, double hi);   // [lo, hi)
  double Normal();                        // standard normal (Box-Muller, cached pair)
  double Normal(double mean, double stddev);
  int UniformInt(int lo, int hi);         // inclusive range [lo, hi]
  bool Bernoulli(double p);
  std::mt19937_64& engine() { return engine_; }

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace fdb::core
