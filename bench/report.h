// The static HTML report (issue 6): results/index.html, one page with every table, every
// figure and a few rollout videos beside their score curves. Paths are relative to the page,
// so the folder can be copied or served as is. A small inline script records, after load,
// how many images and videos failed (data-broken-images / data-broken-videos on <body>), which
// scripts/check-report.sh reads back from headless Chromium.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "bench/table.h"

namespace fdb::bench {

class Report {
 public:
  explicit Report(std::string title);
  void Section(const std::string& id, const std::string& heading);  // <h2 id=...>
  void Paragraph(const std::string& text);                          // escaped text
  void AddTable(const Table& t);                                    // ToHtml + links to md/tex/csv/json
  void AddFigure(const std::string& rel_png, const std::string& caption);
  // A rollout video (H.264 .mp4) with its score-curve figure beside it.
  void AddVideo(const std::string& rel_mp4, const std::string& rel_curve_png,
                const std::string& caption);
  void Provenance(const nlohmann::json& provenance);
  // Writes the page atomically. Throws fdb::Error when a referenced file (relative to the
  // page's folder) does not exist, naming it.
  void Write(const std::string& path) const;
  const std::vector<std::string>& table_ids() const { return table_ids_; }

 private:
  std::string title_;
  std::string body_;
  std::vector<std::string> table_ids_;
  std::vector<std::string> references_;  // relative paths the page links
  std::vector<std::pair<std::string, std::string>> sections_;  // (id, heading) for the contents
};

}  // namespace fdb::bench
