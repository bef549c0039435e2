#include "bench/plot.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>

#include "core/error.h"
#include "core/files.h"

extern char** environ;

namespace fdb::bench {

namespace {

namespace fs = std::filesystem;

// one qualitative palette for every figure (Tableau 10), so a method keeps its colour
constexpr const char* kPalette[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                    "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
constexpr int kPaletteSize = sizeof(kPalette) / sizeof(kPalette[0]);
constexpr const char* kFont = "DejaVu Sans";

// A uniquely named scratch folder, removed with everything in it when it goes out of scope.
class ScratchDir {
 public:
  ScratchDir() : path_(fs::temp_directory_path() / ("fdb_plot_" + core::TempSuffix())) {
    fs::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  std::string operator/(const std::string& name) const { return (path_ / name).string(); }

 private:
  fs::path path_;
};

// A temporary file beside `final_path` (same folder, so the rename is atomic) that is removed
// unless Commit() renamed it into place.
class PendingFile {
 public:
  explicit PendingFile(const std::string& final_path) : final_(final_path) {
    const fs::path p(final_path);
    std::error_code ec;
    if (p.has_parent_path()) {
      fs::create_directories(p.parent_path(), ec);
      if (ec) throw Error(final_path + ": cannot create its folder: " + ec.message());
    }
    // keep the .png ending: cv::imwrite picks the encoder from it
    tmp_ = (p.parent_path() / (".tmp_" + p.stem().string() + "_" + core::TempSuffix() + ".png"))
               .string();
  }
  ~PendingFile() {
    std::error_code ec;
    if (!committed_) fs::remove(tmp_, ec);
  }
  PendingFile(const PendingFile&) = delete;
  PendingFile& operator=(const PendingFile&) = delete;
  const std::string& tmp() const { return tmp_; }
  void Commit() {
    std::error_code ec;
    if (!fs::is_regular_file(tmp_, ec) || fs::file_size(tmp_, ec) == 0) {
      throw Error(final_ + ": the renderer produced no image");
    }
    fs::rename(tmp_, final_, ec);
    if (ec) throw Error(final_ + ": cannot rename into place: " + ec.message());
    committed_ = true;
  }

 private:
  std::string final_, tmp_;
  bool committed_ = false;
};

// gnuplot single-quoted string: no escapes are processed, a quote is doubled
std::string Quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\n' || c == '\r') {
      out += ' ';
      continue;
    }
    if (c == '\'') out += '\'';
    out += c;
  }
  return out + "'";
}

std::string Num(double v) {
  if (!std::isfinite(v)) return "NaN";
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.10g", v);
  return buf;
}

// Runs gnuplot on a script; its stdout and stderr go to a file in the scratch folder. Returns
// the exit status (-1 when it could not be started) and fills `log` with what it printed.
int RunGnuplot(const std::vector<std::string>& args, const std::string& log_path,
               std::string* log) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log_path.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  std::vector<char*> argv;
  std::string prog = "gnuplot";
  argv.push_back(prog.data());
  std::vector<std::string> owned = args;
  for (auto& a : owned) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, "gnuplot", &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) {
    if (log) *log = std::string("cannot start gnuplot: ") + std::strerror(rc);
    return -1;
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) {
      if (log) *log = std::string("waitpid failed: ") + std::strerror(errno);
      return -1;
    }
  }
  if (log) {
    try {
      *log = core::ReadFile(log_path);
    } catch (const Error&) {
      log->clear();
    }
  }
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (log) *log += "\n(gnuplot killed by signal " + std::to_string(WTERMSIG(status)) + ")";
  return -1;
}

// Runs a script (which sets its own output) and throws, with gnuplot's output, on failure.
void Render(const ScratchDir& scratch, const std::string& script, const std::string& out_name) {
  const std::string script_path = scratch / "plot.gp";
  core::WriteFileAtomic(script_path, script);
  std::string log;
  const int rc = RunGnuplot({script_path}, scratch / "gnuplot.log", &log);
  if (rc != 0) {
    if (log.size() > 4000) log = log.substr(0, 4000) + "...";
    throw Error(out_name + ": gnuplot failed (exit status " + std::to_string(rc) + "): " + log);
  }
}

// `missing_nan`: a NaN in a data file is a gap in a line (not for images, whose grid it breaks)
std::string Terminal(const std::string& png_tmp, int width, int height, bool missing_nan = true) {
  std::ostringstream s;
  s << "set terminal pngcairo noenhanced truecolor size " << width << "," << height << " font "
    << Quote(std::string(kFont) + ",10") << " linewidth 1\n"
    << "set output " << Quote(png_tmp) << "\n"
    << "set encoding utf8\n";
  if (missing_nan) s << "set datafile missing 'NaN'\n";
  return s.str();
}

void CheckSize(int width, int height, const std::string& out) {
  if (width < 64 || height < 64 || width > 20000 || height > 20000) {
    throw Error(out + ": figure size " + std::to_string(width) + "x" + std::to_string(height) +
                " is outside 64..20000 pixels");
  }
}

// colours are pasted into the script, so only hex and plain names are accepted
void CheckColor(const std::string& color, const std::string& what, const std::string& out) {
  for (char c : color) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '#') {
      throw Error(out + ": " + what + " has colour \"" + color +
                  "\"; use \"#rrggbb\" or a gnuplot colour name");
    }
  }
}

void CheckRange(const std::optional<std::pair<double, double>>& r, const std::string& what,
                const std::string& out) {
  if (!r) return;
  if (!std::isfinite(r->first) || !std::isfinite(r->second) || !(r->first < r->second)) {
    throw Error(out + ": " + what + " [" + Num(r->first) + ", " + Num(r->second) +
                "] must be finite with lo < hi");
  }
}

void ValidatePlot(const LinePlot& p, const std::string& where, const std::string& out) {
  if (p.series.empty() && p.note.empty()) throw Error(out + ": " + where + " has no series");
  for (size_t i = 0; i < p.series.size(); ++i) {
    const Series& s = p.series[i];
    const std::string name = where + " series " + std::to_string(i) + " \"" + s.label + "\"";
    if (s.x.empty()) throw Error(out + ": " + name + " has no points");
    if (s.y.size() != s.x.size()) {
      throw Error(out + ": " + name + " has " + std::to_string(s.x.size()) + " x but " +
                  std::to_string(s.y.size()) + " y values");
    }
    if (s.lo.size() != s.hi.size() || (!s.lo.empty() && s.lo.size() != s.x.size())) {
      throw Error(out + ": " + name + " has a band of " + std::to_string(s.lo.size()) + " lo and " +
                  std::to_string(s.hi.size()) + " hi values for " + std::to_string(s.x.size()) +
                  " points");
    }
    for (size_t k = 0; k < s.x.size(); ++k) {
      if (!std::isfinite(s.x[k])) {
        throw Error(out + ": " + name + " has a non-finite x at point " + std::to_string(k));
      }
    }
    // a non-finite y is a gap; a series of gaps only has nothing to draw
    if (std::none_of(s.y.begin(), s.y.end(), [](double y) { return std::isfinite(y); })) {
      throw Error(out + ": " + name + " has no finite y");
    }
    if (s.style != "lines" && s.style != "points" && s.style != "linespoints" &&
        s.style != "steps") {
      throw Error(out + ": " + name + " has unknown style \"" + s.style +
                  "\" (lines, points, linespoints, steps)");
    }
    CheckColor(s.color, name, out);
  }
  for (size_t i = 0; i < p.vlines.size(); ++i) {
    if (!std::isfinite(p.vlines[i].x)) {
      throw Error(out + ": " + where + " vertical line " + std::to_string(i) + " has a non-finite x");
    }
    CheckColor(p.vlines[i].color, where + " vertical line " + std::to_string(i), out);
  }
  CheckRange(p.xrange, where + " xrange", out);
  CheckRange(p.yrange, where + " yrange", out);
}

// Writes one panel's data files and returns the gnuplot commands that draw it (after the
// terminal, or inside a multiplot).
std::string PanelScript(const LinePlot& p, const ScratchDir& scratch, const std::string& prefix) {
  std::ostringstream s;
  // reset what a previous panel set
  s << "unset arrow\nunset label\nunset title\nunset xrange\nunset yrange\n"
    << "set xrange [*:*]\nset yrange [*:*]\n";
  s << "set border 3 lc rgb '#444444' lw 1\n"
    << "set tics nomirror out scale 0.6 textcolor rgb '#333333'\n"
    << "set grid back lc rgb '#e0e0e0' lw 1 dt 1\n"
    << "set mxtics\nset mytics\n";
  if (!p.title.empty()) s << "set title " << Quote(p.title) << " font " << Quote(",11") << "\n";
  s << "set xlabel " << Quote(p.xlabel) << "\nset ylabel " << Quote(p.ylabel) << "\n";
  // an empty panel (a note, no series) spans its ranges or [0, 1]
  const auto xr = p.xrange || !p.series.empty() ? p.xrange : std::make_pair(0.0, 1.0);
  const auto yr = p.yrange || !p.series.empty() ? p.yrange : std::make_pair(0.0, 1.0);
  if (xr) s << "set xrange [" << Num(xr->first) << ":" << Num(xr->second) << "]\n";
  if (yr) s << "set yrange [" << Num(yr->first) << ":" << Num(yr->second) << "]\n";
  if (p.legend) {
    s << "set key below horizontal center samplen 2.5 spacing 1.1 width 1 height 1 noopaque "
         "nobox\n";
  } else {
    s << "unset key\n";
  }
  // vertical lines span the graph whatever the ranges; labels sit right of them at the top
  for (size_t i = 0; i < p.vlines.size(); ++i) {
    const VLine& v = p.vlines[i];
    const std::string color = v.color.empty() ? "#555555" : v.color;
    s << "set arrow " << (i + 1) << " from first " << Num(v.x) << ", graph 0 to first " << Num(v.x)
      << ", graph 1 nohead front lc rgb " << Quote(color) << " lw 1.2 dt 2\n";
    if (!v.label.empty()) {
      s << "set label " << (i + 1) << " " << Quote(v.label) << " at first " << Num(v.x)
        << ", graph 1 left offset character 0.4,-0.8 front textcolor rgb "
        << Quote(color) << " font " << Quote(",9") << "\n";
    }
  }
  if (!p.note.empty()) {
    s << "set label " << (p.vlines.size() + 1) << " " << Quote(p.note)
      << " at graph 0.5, graph 0.5 center front textcolor rgb '#555555' font " << Quote(",10") << "\n";
  }
  // one data file per series: x y lo hi
  std::vector<std::string> bands, curves;
  for (size_t i = 0; i < p.series.size(); ++i) {
    const Series& ser = p.series[i];
    const std::string file = scratch / (prefix + "_s" + std::to_string(i) + ".dat");
    std::string data;
    const bool band = !ser.lo.empty();
    for (size_t k = 0; k < ser.x.size(); ++k) {
      data += Num(ser.x[k]) + " " + Num(ser.y[k]);
      if (band) data.append(" ").append(Num(ser.lo[k])).append(" ").append(Num(ser.hi[k]));
      data += "\n";
    }
    core::WriteFileAtomic(file, data);
    const std::string color = ser.color.empty() ? kPalette[i % kPaletteSize] : ser.color;
    if (band) {
      bands.push_back(Quote(file) + " using 1:3:4 with filledcurves notitle lc rgb " +
                      Quote(color) + " fs transparent solid 0.18 noborder");
    }
    std::string style;
    if (ser.style == "lines") style = "lines lw 2";
    if (ser.style == "steps") style = "steps lw 2";
    if (ser.style == "points") style = "points pt 7 ps 0.7";
    if (ser.style == "linespoints") style = "linespoints lw 2 pt 7 ps 0.6";
    curves.push_back(Quote(file) + " using 1:2 with " + style + " lc rgb " + Quote(color) +
                     (ser.dashed ? " dt 2" : " dt 1") + " title " + Quote(ser.label));
  }
  // bands first, so every curve is drawn over every band
  s << "plot ";
  if (p.series.empty()) s << "NaN notitle";  // the note alone, on the panel's axes
  bool first = true;
  for (const auto& part : bands) {
    s << (first ? "" : ", \\\n     ") << part;
    first = false;
  }
  for (const auto& part : curves) {
    s << (first ? "" : ", \\\n     ") << part;
    first = false;
  }
  s << "\n";
  return s.str();
}

std::string FigureScript(const Figure& f, const ScratchDir& scratch, const std::string& png_tmp) {
  std::string script = Terminal(png_tmp, f.width, f.height);
  const int cols = std::min<int>(f.columns, static_cast<int>(f.panels.size()));
  const int rows = (static_cast<int>(f.panels.size()) + cols - 1) / cols;
  const bool multi = f.panels.size() > 1 || !f.title.empty();
  if (multi) {
    script += "set multiplot layout " + std::to_string(rows) + "," + std::to_string(cols) +
              " rowsfirst";
    if (!f.title.empty()) script += " title " + Quote(f.title) + " font " + Quote(",13");
    script += "\n";
  }
  for (size_t i = 0; i < f.panels.size(); ++i) {
    script += PanelScript(f.panels[i], scratch, std::string("p").append(std::to_string(i)));
  }
  if (multi) script += "unset multiplot\n";
  script += "set output\n";
  return script;
}

void CheckPng(const std::string& png) {
  if (png.empty()) throw Error("figure output path is empty");
}

}  // namespace

bool GnuplotAvailable() {
  ScratchDir scratch;
  return RunGnuplot({"-e", "set terminal pngcairo"}, scratch / "probe.log", nullptr) == 0;
}

void WriteFigure(const Figure& f, const std::string& png) {
  CheckPng(png);
  if (f.panels.empty()) throw Error(png + ": figure has no panels");
  if (f.columns < 1) throw Error(png + ": figure has " + std::to_string(f.columns) + " columns");
  CheckSize(f.width, f.height, png);
  for (size_t i = 0; i < f.panels.size(); ++i) {
    ValidatePlot(f.panels[i], "panel " + std::to_string(i), png);
  }
  ScratchDir scratch;
  PendingFile out(png);
  Render(scratch, FigureScript(f, scratch, out.tmp()), png);
  out.Commit();
}

void WritePlot(const LinePlot& p, const std::string& png, int width, int height) {
  Figure f;
  f.panels = {p};
  f.width = width;
  f.height = height;
  WriteFigure(f, png);
}

void WriteHeatmap(const Heatmap& h, const std::string& png) {
  CheckPng(png);
  CheckSize(h.width, h.height, png);
  if (h.values.empty() || h.values[0].empty()) throw Error(png + ": heatmap has no values");
  const size_t rows = h.values.size(), cols = h.values[0].size();
  for (size_t r = 0; r < rows; ++r) {
    if (h.values[r].size() != cols) {
      throw Error(png + ": heatmap row " + std::to_string(r) + " has " +
                  std::to_string(h.values[r].size()) + " values, row 0 has " + std::to_string(cols));
    }
  }
  if (!h.xticks.empty() && h.xticks.size() != cols) {
    throw Error(png + ": heatmap has " + std::to_string(h.xticks.size()) + " x tick labels for " +
                std::to_string(cols) + " columns");
  }
  if (!h.yticks.empty() && h.yticks.size() != rows) {
    throw Error(png + ": heatmap has " + std::to_string(h.yticks.size()) + " y tick labels for " +
                std::to_string(rows) + " rows");
  }
  if (h.digits < 0 || h.digits > 12) throw Error(png + ": heatmap digits must be in 0..12");
  double lo = INFINITY, hi = -INFINITY;
  for (const auto& row : h.values) {
    for (double v : row) {
      if (std::isnan(v)) continue;
      if (!std::isfinite(v)) throw Error(png + ": heatmap holds an infinite value");
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  if (lo > hi) throw Error(png + ": heatmap has no finite values");
  if (lo == hi) {
    lo -= 0.5;
    hi += 0.5;
  }

  // pixels as "x y value" triples; labels split by the text colour that reads on the cell
  ScratchDir scratch;
  std::string pixels, dark_labels, light_labels;
  for (size_t r = 0; r < rows; ++r) {
    for (size_t c = 0; c < cols; ++c) {
      const double v = h.values[r][c];
      pixels += std::to_string(c) + " " + std::to_string(r) + " " + Num(v) + "\n";
      if (c + 1 == cols) pixels += "\n";  // one scan line per row
      if (!h.annotate || std::isnan(v)) continue;
      char text[64];
      std::snprintf(text, sizeof(text), "%.*f", h.digits, v);
      const std::string line = std::to_string(c) + " " + std::to_string(r) + " \"" + text + "\"\n";
      // the palette is dark at its low end
      ((v - lo) / (hi - lo) < 0.55 ? light_labels : dark_labels) += line;
    }
  }
  core::WriteFileAtomic(scratch / "pixels.dat", pixels);
  core::WriteFileAtomic(scratch / "dark.dat", dark_labels);
  core::WriteFileAtomic(scratch / "light.dat", light_labels);

  PendingFile out(png);
  std::ostringstream s;
  s << Terminal(out.tmp(), h.width, h.height, /*missing_nan=*/false);
  if (!h.title.empty()) s << "set title " << Quote(h.title) << " font " << Quote(",12") << "\n";
  s << "set xlabel " << Quote(h.xlabel) << "\nset ylabel " << Quote(h.ylabel) << "\n"
    << "set xrange [-0.5:" << cols - 0.5 << "]\n"
    << "set yrange [" << rows - 0.5 << ":-0.5]\n"  // row 0 at the top, as in a table
    << "set cbrange [" << Num(lo) << ":" << Num(hi) << "]\n"
    << "set palette defined (0 '#440154', 0.25 '#3b528b', 0.5 '#21918c', 0.75 '#5ec962', "
       "1 '#fde725')\n"
    << "set border lc rgb '#444444'\nset tics out nomirror scale 0 textcolor rgb '#333333'\n"
    << "set cbtics scale 0.5\nunset key\nunset grid\n"
    // NaN cells are left undrawn, so this light grey shows through
    << "set object 1 rectangle from graph 0,0 to graph 1,1 behind fc rgb '#f2f2f2' "
       "fs solid noborder\n";
  auto ticks = [&](const char* axis, const std::vector<std::string>& labels) {
    if (labels.empty()) {
      s << "set " << axis << " 1\n";
      return;
    }
    s << "set " << axis << " (";
    for (size_t i = 0; i < labels.size(); ++i) s << (i ? ", " : "") << Quote(labels[i]) << " " << i;
    s << ")\n";
  };
  ticks("xtics", h.xticks);
  ticks("ytics", h.yticks);
  size_t longest = 0;
  for (const auto& t : h.xticks) longest = std::max(longest, t.size());
  if (longest * cols > 60) s << "set xtics rotate by 30 right\n";
  s << "plot " << Quote(scratch / "pixels.dat") << " using 1:2:3 with image";
  if (!dark_labels.empty()) {
    s << ", \\\n     " << Quote(scratch / "dark.dat")
      << " using 1:2:3 with labels textcolor rgb '#111111'";
  }
  if (!light_labels.empty()) {
    s << ", \\\n     " << Quote(scratch / "light.dat")
      << " using 1:2:3 with labels textcolor rgb '#ffffff'";
  }
  s << "\nset output\n";
  Render(scratch, s.str(), png);
  out.Commit();
}

namespace {

// One frame per request, reading each video once from its start (frame-accurate whatever the
// container's index says); an index past the end gets the last frame.
std::vector<cv::Mat> ReadFrames(const std::vector<StripFrame>& frames, const std::string& png) {
  std::map<std::string, std::vector<size_t>> by_video;
  for (size_t i = 0; i < frames.size(); ++i) by_video[frames[i].video].push_back(i);
  std::vector<cv::Mat> out(frames.size());
  for (const auto& [video, requests] : by_video) {
    if (!fs::is_regular_file(video)) throw Error(png + ": video not found: " + video);
    cv::VideoCapture cap(video, cv::CAP_FFMPEG);
    if (!cap.isOpened()) throw Error(png + ": cannot decode video " + video);
    int wanted = 0;
    for (size_t i : requests) wanted = std::max(wanted, frames[i].frame);
    cv::Mat frame, last;
    int index = -1;
    std::map<int, cv::Mat> got;
    while (index < wanted && cap.read(frame)) {
      ++index;
      last = frame.clone();
      for (size_t i : requests) {
        if (frames[i].frame == index) got[index] = last;
      }
    }
    if (last.empty()) throw Error(png + ": video " + video + " has no frames");
    for (size_t i : requests) {
      const auto it = got.find(frames[i].frame);
      out[i] = it != got.end() ? it->second : last;  // clamped to the last frame
    }
  }
  return out;
}

// A frame scaled to `width`, with its caption on a white strip below.
cv::Mat CaptionedTile(const cv::Mat& frame, const std::string& caption, int width) {
  const int height = std::max(1, static_cast<int>(std::lround(
                                     static_cast<double>(frame.rows) * width / frame.cols)));
  cv::Mat scaled;
  cv::resize(frame, scaled, cv::Size(width, height), 0, 0, cv::INTER_AREA);
  const int strip = 28;
  cv::Mat tile(height + strip, width, CV_8UC3, cv::Scalar(255, 255, 255));
  scaled.copyTo(tile(cv::Rect(0, 0, width, height)));
  if (!caption.empty()) {
    // shrink, then shorten with "...", until the caption fits the tile
    const int font = cv::FONT_HERSHEY_SIMPLEX;
    double scale = 0.5;
    std::string text = caption;
    int baseline = 0;
    cv::Size size = cv::getTextSize(text, font, scale, 1, &baseline);
    while (size.width > width - 8 && scale > 0.34) {
      scale -= 0.04;
      size = cv::getTextSize(text, font, scale, 1, &baseline);
    }
    while (size.width > width - 8 && text.size() > 1) {
      text = text.substr(0, text.size() - (text.size() > 4 ? 4 : 1)) + "...";
      size = cv::getTextSize(text, font, scale, 1, &baseline);
    }
    const cv::Point at((width - size.width) / 2, height + (strip + size.height) / 2);
    cv::putText(tile, text, at, font, scale, cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
  }
  return tile;
}

}  // namespace

void WriteEpisodeStrip(const LinePlot& curve, const std::vector<StripFrame>& frames,
                       const std::string& png, int width) {
  CheckPng(png);
  const int curve_height = std::max(64, width * 2 / 5);
  CheckSize(width, curve_height, png);
  ValidatePlot(curve, "curve", png);
  if (frames.empty()) throw Error(png + ": episode strip has no frames");
  for (size_t i = 0; i < frames.size(); ++i) {
    if (frames[i].frame < 0) {
      throw Error(png + ": strip frame " + std::to_string(i) + " has a negative index");
    }
  }
  const int n = static_cast<int>(frames.size());
  const int gap = 6;
  const int tile_width = (width - gap * (n + 1)) / n;
  if (tile_width < 16) {
    throw Error(png + ": " + std::to_string(n) + " frames do not fit in " + std::to_string(width) +
                " pixels");
  }

  // the curve first (gnuplot), then the frames (OpenCV), composed into one image
  ScratchDir scratch;
  const std::string curve_png = scratch / "curve.png";
  {
    Figure f;
    f.panels = {curve};
    f.width = width;
    f.height = curve_height;
    Render(scratch, FigureScript(f, scratch, curve_png), png);
  }
  cv::Mat top = cv::imread(curve_png, cv::IMREAD_COLOR);
  if (top.empty()) throw Error(png + ": cannot read the curve gnuplot rendered");
  if (top.cols != width) cv::resize(top, top, cv::Size(width, top.rows * width / top.cols));

  const std::vector<cv::Mat> images = ReadFrames(frames, png);
  std::vector<cv::Mat> tiles;
  int tile_height = 0;
  for (int i = 0; i < n; ++i) {
    tiles.push_back(CaptionedTile(images[i], frames[i].caption, tile_width));
    tile_height = std::max(tile_height, tiles.back().rows);
  }
  // frames of different aspect ratios are padded to one height with white
  std::vector<cv::Mat> row_parts;
  const cv::Scalar white(255, 255, 255);
  row_parts.push_back(cv::Mat(tile_height, gap, CV_8UC3, white));
  for (auto& tile : tiles) {
    if (tile.rows < tile_height) {
      cv::copyMakeBorder(tile, tile, 0, tile_height - tile.rows, 0, 0, cv::BORDER_CONSTANT, white);
    }
    row_parts.push_back(tile);
    row_parts.push_back(cv::Mat(tile_height, gap, CV_8UC3, white));
  }
  cv::Mat strip;
  cv::hconcat(row_parts, strip);
  if (strip.cols < width) {
    cv::copyMakeBorder(strip, strip, 0, 0, 0, width - strip.cols, cv::BORDER_CONSTANT, white);
  }
  cv::Mat bottom_pad(gap, width, CV_8UC3, white);
  cv::Mat composed;
  cv::vconcat(std::vector<cv::Mat>{top, strip, bottom_pad}, composed);

  PendingFile out(png);
  bool written = false;
  try {
    written = cv::imwrite(out.tmp(), composed);
  } catch (const cv::Exception& e) {
    throw Error(png + ": cannot write PNG: " + e.what());
  }
  if (!written) throw Error(png + ": cannot write PNG");
  out.Commit();
}

}  // namespace fdb::bench
