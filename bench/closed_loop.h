// `fdbench closed-loop` (issue 18; docs/closed-loop.md): the streaming Monitor inside the
// rollout, an intervention on its first alarm, and a counterfactual fork that says what the
// alarm was worth.
//
// Every episode runs once as if no monitor were there (the Monitor watches every step's
// embedding but acts on nothing); this is the "continue" branch. The first alarm comes with
// the embedding of some step t, whose action is already on its way: the intervention takes
// effect from step t + 1. After step t the simulator's full state (sim::EnvSnapshot) and the
// failure tracker are copied, and the intervened branch starts from that copy:
// - stop: the robot holds still; the episode ends there, labelled stopped (a failure unless
//   the task is already achieved);
// - takeover: the scripted expert, standing in for a human operator, continues from the true
//   state with the plan's subgoals that are not yet achieved (FailureTracker::AchievedPrefix),
//   for at most `takeover_steps` steps; the task's predicate decides;
// - replan: the policy's own state at the alarm is rebuilt by replaying the episode's prefix
//   with a fresh policy from the same seed (every policy is a deterministic function of its
//   seed and observations); the replayed simulator state must equal the snapshot byte for
//   byte (else fdb::Error); then Policy::Replan() and on, with a replan at each later alarm,
//   at most `max_replans` in all.
// Alarms are then necessary (the continued run fails) or unnecessary, and for takeover /
// replan rescued (fails, then succeeds with the intervention), harmful (the reverse) or
// neutral; episodes without an alarm are missed failures or clean successes.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bench/table.h"
#include "core/episode.h"

namespace fdb::bench {

enum class OnAlarm { kStop, kTakeover, kReplan };
OnAlarm ParseOnAlarm(const std::string& name);  // stop, takeover, replan; fdb::Error otherwise
const char* OnAlarmName(OnAlarm a);

struct ClosedLoopConfig {
  std::string suite = "libero10";
  std::vector<int> tasks;  // empty = every task
  std::string policy = "scripted";
  std::string policy_file;  // learned policies: other weights
  int episodes_per_task = 10;
  uint64_t seed = 0;  // collection seed: episode k of a task is collect's episode k
  // the detector: a Hide-and-Seek file (HideAndSeek::Save) with its band, or without one and
  // `train_data` to calibrate it; or only `train_data`: fitted on its split-seed-0 training
  // episodes. Bands (functional, at `alpha`) are calibrated on every success of `train_data`
  // outside those training episodes.
  std::string detector;
  std::string train_data;
  std::optional<double> alpha;  // default 0.2; with a banded file, must be the file's or absent
  int train_epochs = 0;         // > 0: Hide-and-Seek's epochs for train_data (default: its preset's)
  // train_data's split (as `fdbench eval --seen --unseen`): 0 and 0 = the protocol's default
  int seen_tasks = 0, unseen_tasks = 0;
  OnAlarm on_alarm = OnAlarm::kStop;
  // the assistance curve (stop / takeover): the same episodes under a band per alpha (needs
  // train_data's calibration successes), with "no monitor" and "oracle at onset" (the
  // intervention exactly at the simulator's onset) as references; empty = none
  std::vector<double> sweep_alphas;
  // baselines (registry names) judged on the sweep beside Hide-and-Seek: fitted on the same
  // training episodes at their default configs, their first alarms taken from their causal
  // curves on the run without a monitor, the intervention from a replay of the episode to
  // that step
  std::vector<std::string> sweep_methods;
  // their configs by name (`fdbench paper` passes the ones it chose on seen tasks); a method
  // without one runs at its defaults
  std::map<std::string, nlohmann::json> sweep_configs;
  int takeover_steps = 300;     // the operator's budget
  int max_replans = 3;
  int jobs = 1;
  // the first K episodes of each task as OUT/videos/ep_<id>.mp4: the monitored branch, its
  // frames captioned with the Monitor's score and band, then the intervention's
  int video_per_task = 0;
  int video_size = 256;
  std::string out;              // closed_loop.json and tables/
  // the stem of the tables and the figure: closed_loop_NAME, assistance_NAME (default: the suite)
  std::string name;
  bool quiet = false;
};

// One episode, both branches.
struct ClosedLoopEpisode {
  int id = 0, task = 0;
  uint64_t seed = 0;
  // the continued branch (no monitor acting): collect's episode
  bool success_continue = false;
  int length_continue = 0;
  std::optional<int> onset_step;
  core::FailureType failure_type = core::FailureType::kNone;
  // the first alarm: the control step whose action it withheld (-1: none), its window
  int alarm_step = -1, alarm_window = -1;
  // the monitored branch (= the continued one without an alarm)
  bool success_monitored = false;
  int length_monitored = 0;
  bool stopped = false;
  int interventions = 0;
  int expert_steps = 0;  // takeover: the operator's steps
  // irreversible events (drop, collision) at or after the alarm in the continued branch, and
  // how many of them the monitored branch did not have
  int irreversible_after_alarm = 0, harm_avoided = 0;
  std::string verdict;  // clean, missed, necessary, unnecessary (stop) / rescued, harmful, neutral
  std::string video;    // relative to the output folder, "" when none
  bool necessary() const { return alarm_step >= 0 && !success_continue; }
};

struct ClosedLoopSummary {
  int episodes = 0, alarms = 0, necessary = 0, unnecessary = 0, rescued = 0, harmful = 0, neutral = 0;
  int missed = 0, clean = 0, stopped = 0, harm_avoided = 0, irreversible_after_alarm = 0;
  double success_no_monitor = 0, success_with_monitor = 0;
  double interventions_per_episode = 0;
  double unnecessary_rate = 0;  // unnecessary / alarms (NaN without alarms)
  double rescue_rate = 0;       // rescued / necessary (NaN without necessary alarms)
  // P(success | intervene at the alarm) - P(success | continue), over the alarmed episodes
  double recovery_gain = 0;
  // (simulator onset - alarm) / control rate, over alarmed failures with an onset; negative:
  // the alarm came after the irreversible event
  double lead_seconds_mean = 0, lead_seconds_sd = 0;
  int lead_count = 0;
  double monitor_us_per_step = 0;  // Monitor::Step inside the loop
  double policy_ms_per_step = 0;   // Policy::Act, for scale
  double seconds = 0;
  // of `seconds`, the part before any episode ran: the detector and the baselines' refits
  // (0 where another rank prepared the run)
  double prepare_seconds = 0;
};

struct SweepPoint {
  double alpha = 0;
  ClosedLoopSummary summary;
};
struct SweepCurve {
  std::string method, label;  // "hide-and-seek", "Hide-and-Seek"; a baseline's name and display name
  std::vector<SweepPoint> points;
  std::string skipped;        // why a baseline did not apply to this policy's episodes
};

// The sweep's default alphas, 0.01 to 0.5.
std::vector<double> AssistanceAlphas();

struct ClosedLoopResult {
  std::vector<ClosedLoopEpisode> episodes;  // by id
  ClosedLoopSummary summary;
  double alpha = 0;
  std::string detector;  // the file the Monitor ran
  Table table;
  // with sweep_alphas: one point per alpha, the oracle at onset, the table and figure
  std::vector<SweepCurve> sweep;  // Hide-and-Seek first
  std::optional<ClosedLoopSummary> oracle;
  std::optional<Table> sweep_table;
  std::string figure;  // OUT/figures/assistance_<suite>.png ("" without gnuplot)
};

// Runs every episode (deterministic whatever `jobs` is), writes OUT/closed_loop.json (config,
// summary, every episode) and OUT/tables/closed_loop_<suite>.{md,tex,csv,json}. Bad input (an
// unknown policy or task, a detector for another embedding dimension, calibration data of
// another suite or policy, replan for a policy that cannot replan) fails before any episode.
// Every episode's outcome (both branches, its sweep points, the oracle's) is kept in
// OUT/episodes/ep_<id>.json under a key of the run's config and the detector's bytes, and a
// kept one is read rather than run again: a killed run resumes where it stopped, and MPI ranks
// (ClosedLoopEpisodes) share a run's episodes.
ClosedLoopResult RunClosedLoop(const ClosedLoopConfig& config);

// A closed-loop run's episodes as separate pieces of work: the constructor checks and
// prepares as RunClosedLoop does (the same errors, before any episode; with `lock`, it holds
// the folder's lock while it lives), Run(ids) runs those episodes that are not kept yet and
// keeps them. RunClosedLoop afterwards finds them and writes the tables. The records are the
// same whichever process ran them.
class ClosedLoopEpisodes {
 public:
  ClosedLoopEpisodes(const ClosedLoopConfig& config, bool lock);
  ~ClosedLoopEpisodes();
  std::vector<int> Ids() const;      // every episode id of the run, in order
  std::vector<int> Missing() const;  // those without a kept record
  void Run(const std::vector<int>& ids) const;
  // Takes the folder's lock (when not held) and the process's own jobs and quiet: a run
  // prepared without the lock for MPI items, taken over by RunClosedLoop on rank 0.
  void Hold(int jobs, bool quiet);
  struct State;
  const State& state() const { return *s_; }

 private:
  std::unique_ptr<State> s_;
};

// Under MPI (bench/cluster.h): the episodes of `config` that are not kept yet, one work item
// each ("closed-loop-episodes", all of one expected cost), run over the ranks; afterwards
// RunClosedLoop on rank 0 finds every record and writes the tables. In one process: nothing.
// Several runs (the paper's datasets) go out as one batch of items; a run that fails its checks
// is left to RunClosedLoop on rank 0, which reports the error. Rank 0 keeps each run it
// prepared, and RunClosedLoop takes it over rather than preparing it again.
void RunClosedLoopOverRanks(const ClosedLoopConfig& config);
void RunClosedLoopOverRanks(const std::vector<ClosedLoopConfig>& configs);
// A "closed-loop-episodes" item on this rank with `jobs` threads: its config's episodes `ids`.
// A rank keeps each config's prepared state (its detector and fitted baselines) for the
// next items of the same run.
void RunClosedLoopEpisodesItem(const nlohmann::json& spec, int jobs);
// what a closed-loop config carries to another rank (jobs and quiet are the rank's own)
nlohmann::json ClosedLoopSpec(const ClosedLoopConfig& config);
ClosedLoopConfig ClosedLoopConfigFromSpec(const nlohmann::json& spec);

// The measures of a set of episodes (the table's row).
ClosedLoopSummary SummarizeClosedLoop(const std::vector<ClosedLoopEpisode>& episodes, OnAlarm on_alarm, int control_hz);

nlohmann::json ToJson(const ClosedLoopEpisode& e);
// the inverse of ToJson (a json error on a missing or bad field)
ClosedLoopEpisode ClosedLoopEpisodeFromJson(const nlohmann::json& j);

}  // namespace fdb::bench
