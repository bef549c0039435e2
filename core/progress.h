// A progress bar on stderr: count, rate, ETA and an optional status text. Quiet when stderr
// is not a terminal or when constructed quiet. Safe to Tick() from several threads.
#pragma once

#include <chrono>
#include <cstddef>
#include <mutex>
#include <string>

namespace fdb::core {

class ProgressBar {
 public:
  ProgressBar(std::string label, size_t total, bool quiet = false);
  ~ProgressBar();  // prints the final line (when not quiet)
  void Tick(size_t n = 1);
  void SetStatus(const std::string& status);  // e.g. "success 87%"
  bool enabled() const { return enabled_; }
  // formats one line; exposed for tests: "label  12/50  [=====>    ]  3.1/s  ETA 0:12  status"
  static std::string Format(const std::string& label, size_t done, size_t total,
                            double elapsed_s, const std::string& status, int width = 30);

 private:
  void DrawLocked(bool final_line);
  std::string label_;
  size_t total_, done_ = 0;
  bool enabled_;
  std::string status_;
  std::chrono::steady_clock::time_point start_, last_draw_;
  std::mutex mu_;
};

bool StderrIsTerminal();

}  // namespace fdb::core
