#include "core/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace fdb::core {

namespace {

constexpr auto kMinRedraw = std::chrono::milliseconds(100);  // at most ~10 draws per second

std::string Clock(double seconds) {
  const long s = std::lround(std::max(0.0, seconds));
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%ld:%02ld", s / 60, s % 60);
  return buf;
}

}  // namespace

bool StderrIsTerminal() { return isatty(2) == 1; }

ProgressBar::ProgressBar(std::string label, size_t total, bool quiet)
    : label_(std::move(label)),
      total_(total),
      enabled_(!quiet && StderrIsTerminal()),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_ - kMinRedraw) {}

ProgressBar::~ProgressBar() {
  std::lock_guard<std::mutex> lock(mu_);
  if (enabled_) DrawLocked(true);
}

void ProgressBar::Tick(size_t n) {
  std::lock_guard<std::mutex> lock(mu_);
  done_ += n;
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_draw_ >= kMinRedraw) DrawLocked(false);
}

void ProgressBar::SetStatus(const std::string& status) {
  std::lock_guard<std::mutex> lock(mu_);
  status_ = status;
}

std::string ProgressBar::Format(const std::string& label, size_t done, size_t total,
                                double elapsed_s, const std::string& status, int width) {
  std::string line = label + "  " + std::to_string(done) + "/" + std::to_string(total) + "  [";
  // the bar: '=' for the done part, '>' at its head, spaces for the rest
  const double frac = total == 0 ? 1.0 : std::min(1.0, static_cast<double>(done) / total);
  const int filled = static_cast<int>(frac * width);
  line.append(static_cast<size_t>(filled), '=');
  if (filled < width) {
    line += '>';
    line.append(static_cast<size_t>(width - filled - 1), ' ');
  }
  line += "]  ";
  const double rate = elapsed_s > 0 ? static_cast<double>(done) / elapsed_s : 0.0;
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.1f/s", rate);
  line += buf;
  if (done >= total) {
    line += "  ETA 0:00";
  } else if (rate > 0) {
    line += "  ETA " + Clock(static_cast<double>(total - done) / rate);
  } else {
    line += "  ETA -:--";
  }
  if (!status.empty()) line += "  " + status;
  return line;
}

void ProgressBar::DrawLocked(bool final_line) {
  const auto now = std::chrono::steady_clock::now();
  last_draw_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const std::string line = Format(label_, done_, total_, elapsed, status_);
  // "\x1b[K" clears what a longer previous line left behind
  std::fprintf(stderr, "\r%s\x1b[K%s", line.c_str(), final_line ? "\n" : "");
  std::fflush(stderr);
}

}  // namespace fdb::core
