#pragma once

#include "detector/hide_and_seek.h"
#include "detector/synthetic.h"

namespace fdb::detector::testing {

inline std::vector<const core::Episode*> Ptrs(const std::vector<core::Episode>& eps) {
  std::vector<const core::Episode*> out;
  for (const auto& e : eps) out.push_back(&e);
  return out;
}

inline HnsConfig TinyConfig(const std::string& backbone = "lstm", int context = 0) {
  HnsConfig c;
  c.backbone = backbone;
  c.hidden = 12;
  c.window = 4;
  c.context = context;
  c.epochs = 3;
  c.warmup_epochs = 1;
  c.batch_size = 8;
  c.lr = 5e-3f;
  return c;
}

inline std::vector<core::Episode> TinyData(int n = 16, int dim = 6, uint64_t seed = 1) {
  SyntheticOptions o;
  o.episodes = n;
  o.dim = dim;
  o.min_steps = 20;
  o.max_steps = 30;
  o.seed = seed;
  return MakeSyntheticEpisodes(o);
}

}  // namespace fdb::detector::testing
