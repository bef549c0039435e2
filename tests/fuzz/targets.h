// Fuzz targets (issue 21; docs/reliability.md): each feeds bytes to one reader of outside input.
// A reader must answer bad bytes with fdb::Error; any other exception, a crash, a hang or a
// sanitizer report is a bug. The same functions run under libFuzzer (-DFDB_FUZZ=ON, clang,
// ASan + UBSan: fuzz_<target>) and, in every build, in the replay test that feeds them each
// committed corpus and regression input (tests/fuzz/corpus/<target>/, regressions/<target>/).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/episode.h"
#include "detector/hide_and_seek.h"

namespace fdb::fuzz {

struct Target {
  std::string name;
  void (*run)(const uint8_t* data, size_t size);  // lets fdb::Error through
};

// npy, manifest, init-states, detector, hns-checkpoint, policy-file, score-csv, score-export,
// table-json, cli
const std::vector<Target>& Targets();
const Target& FindTarget(const std::string& name);

// The small Hide-and-Seek fit of the hns-checkpoint target: its training data, config and
// options. fuzz_seeds stops the same fit after one epoch for the target's valid checkpoint, so
// the two must not drift apart.
struct TinyFit {
  std::vector<core::Episode> episodes;
  detector::HnsConfig config;
  detector::FitOptions options;
};
TinyFit CheckpointFit();

// A valid score export (`<dir>/m.json`) of the score-export target's episodes and split, for
// its seed corpus (fuzz_seeds).
void WriteScoreExportSeed(const std::string& dir);

// Runs one input; true when the reader accepted it, false when it raised fdb::Error.
bool RunOne(const Target& target, const uint8_t* data, size_t size);

}  // namespace fdb::fuzz
