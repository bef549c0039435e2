// Figures (issue 6) drawn by gnuplot (Debian's gnuplot-nox, pngcairo terminal), driven from
// C++: data goes to a temporary folder, gnuplot renders to a temporary PNG, which is renamed
// into place only when gnuplot succeeded. No hand-written rasteriser.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace fdb::bench {

struct Series {
  std::string label;
  std::vector<double> x, y;
  std::vector<double> lo, hi;  // optional shaded band (same size as x), e.g. mean ± sd
  std::string style = "lines";  // "lines", "points", "linespoints", "steps"
  std::string color;            // optional gnuplot colour ("#1f77b4"); empty = palette
  bool dashed = false;
};

struct VLine {
  double x = 0;
  std::string label;
  std::string color = "#555555";
};

struct LinePlot {
  std::string title, xlabel, ylabel;
  std::vector<Series> series;
  std::vector<VLine> vlines;
  std::optional<std::pair<double, double>> xrange, yrange;
  bool legend = true;
  // drawn in the middle of the panel; a panel with a note may have no series (say why there
  // is nothing to draw, e.g. a metric undefined on one class): its axes span the given ranges
  // or [0, 1]
  std::string note;
};

// One or more panels in a grid (columns per row), one PNG.
struct Figure {
  std::string title;
  std::vector<LinePlot> panels;
  int columns = 1;
  int width = 900, height = 560;  // pixels of the whole figure
};

struct Heatmap {
  std::string title, xlabel, ylabel;
  std::vector<std::string> xticks, yticks;
  std::vector<std::vector<double>> values;  // [row = y][col = x]; NaN cells drawn blank
  bool annotate = true;                     // print each value in its cell
  int digits = 1;
  int width = 640, height = 520;
};

// Throw fdb::Error naming the output on bad input (series with mismatched sizes, non-finite
// x, empty figure) or when gnuplot fails (its stderr in the message). Nothing is left at
// `png` on failure.
void WriteFigure(const Figure& f, const std::string& png);
void WritePlot(const LinePlot& p, const std::string& png, int width = 900, int height = 560);
void WriteHeatmap(const Heatmap& h, const std::string& png);

// A qualitative episode strip: the curve plot on top, and below it one frame per entry read
// from an H.264 video (OpenCV VideoCapture), each captioned, composed into one PNG.
struct StripFrame {
  std::string video;  // path of the rollout video
  int frame = 0;      // 0-based frame index (clamped to the video's last frame)
  std::string caption;
};
void WriteEpisodeStrip(const LinePlot& curve, const std::vector<StripFrame>& frames,
                       const std::string& png, int width = 900);

// True when a gnuplot with the pngcairo terminal is on PATH (install-deps installs it).
bool GnuplotAvailable();

}  // namespace fdb::bench
