// Outside detectors' scores for `fdbench eval --scores PATH` (issue 19; docs/protocol.md, "Score
// files in"): a method fdbench does not implement enters every table of the run beside the
// built-in ones, evaluated by the same code.
//
// Two formats:
// - fdbench's own score export, `.../seed<k>/<method>.json` + its `.npy` (ExportScores). The
//   file for each split seed of the run is read from the sibling `seed<j>` folder, and must
//   have been computed on that split: the same split seed and train / calib / eval rows.
// - a CSV with one method per file: rows `episode_id,window,score` (window 0-based; an optional
//   header row of those names), optionally preceded by `# method: NAME, window: W` (display
//   name, default the file's stem; steps per window, default the protocol's window for the
//   dataset). Its scores serve every split seed, for methods that need no training on the split.
//
// Validation, with errors naming the file and the episode: every episode a split evaluates or
// calibrates on (calib, eval-seen, eval-unseen) is present, each with exactly
// ceil(length / W) windows, all finite; no episode the dataset lacks; no duplicated window.
// Training episodes may be left out.
#pragma once

#include <string>
#include <vector>

#include "bench/experiment.h"
#include "bench/protocol.h"
#include "core/episode.h"

namespace fdb::bench {

struct OutsideMethod {
  std::string name;  // display name
  std::string path;  // as given
  int window = 0;    // steps per window
  std::vector<ScoreSet> sets;  // one per split, in the order of `splits`
};

OutsideMethod LoadOutsideScores(const std::string& path, const std::vector<const core::Episode*>& episodes,
                                const std::vector<Split>& splits, int default_window);

// The same method from curves in memory (the Python module's evaluate()): `curves` holds one
// list of per-episode curves (dataset order) for every split, or a single list that serves
// them all; an empty curve is a missing episode. Checked as a CSV's rows are, with errors
// naming `where` and the episode.
OutsideMethod OutsideFromCurves(const std::string& name, int window,
                                const std::vector<std::vector<std::vector<float>>>& curves,
                                const std::vector<const core::Episode*>& episodes, const std::vector<Split>& splits,
                                const std::string& where);

}  // namespace fdb::bench
