// The streaming runtime monitor: one Step per environment step. It keeps its own window
// buffer, allocates nothing after construction, and does O(1) work per step for context "all"
// with a recurrent or MLP backbone (O(k) for a context of k windows; the Transformer with
// context "all" is O(t) through its key / value cache, up to MonitorOptions::max_windows).
//
// Scores are produced when a window completes (every `window` steps), exactly as
// HideAndSeek::Score computes them offline, so the calibrated band applies unchanged; Finish()
// scores a trailing partial window at the end of an episode.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "detector/conformal.h"
#include "detector/hide_and_seek.h"

namespace fdb::detector {

struct MonitorOutput {
  float score = 0;         // latest window score (0 before the first window completes)
  float threshold = 0;     // band value u_t at window_index
  bool alarm = false;      // score >= threshold for the window that completed at this step
  int window_index = -1;   // index of the latest scored window (-1 before the first)
  bool updated = false;    // a window completed (and was scored) at this step
};

struct MonitorOptions {
  int max_windows = 4096;  // key / value cache capacity (Transformer with context "all" only)
};

class Monitor {
 public:
  Monitor(const HideAndSeek& detector, const Band& band, const MonitorOptions& options = {});
  // Loads a detector file saved with a band (HideAndSeek::Save(path, band)).
  static Monitor Load(const std::string& path, const MonitorOptions& options = {});

  // One environment step. Throws fdb::Error when the size is wrong or a value is not finite.
  MonitorOutput Step(std::span<const float> embedding);
  MonitorOutput Finish();   // scores the partial window, if any
  void Reset();             // start a new episode
  bool alarmed() const { return alarmed_; }  // some window alarmed since Reset
  int first_alarm_window() const { return first_alarm_; }
  int input_dim() const { return d_; }
  int window() const { return w_; }

 private:
  MonitorOutput ScoreWindow();
  int d_, w_, context_, h_;
  std::unique_ptr<nn::SequenceModel> backbone_;
  nn::Slot head_w_, head_b_;
  nn::FloatVector params_;
  nn::Vec mean_, inv_std_, sum_, z_, y_;
  nn::Mat ring_;  // last `context` standardised windows (context k only)
  nn::StreamState state_, scratch_;
  Band band_;
  int count_ = 0, windows_ = 0, first_alarm_ = -1;
  bool alarmed_ = false;
  MonitorOutput last_;
};

}  // namespace fdb::detector
