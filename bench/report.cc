#include "bench/report.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <utility>

#include "core/error.h"
#include "core/files.h"

namespace fdb::bench {

namespace {

namespace fs = std::filesystem;

// A relative file path as a URL (percent-encoded, so '#', '?' and spaces stay part of the
// name), then escaped for an attribute.
std::string UrlAttr(const std::string& rel) {
  std::string url;
  for (unsigned char c : rel) {
    if (std::isalnum(c) || c == '-' || c == '.' || c == '_' || c == '~' || c == '/') {
      url += static_cast<char>(c);
    } else {
      char buf[4];
      std::snprintf(buf, sizeof(buf), "%%%02X", c);
      url += buf;
    }
  }
  return HtmlEscape(url);
}

void CheckRelative(const std::string& rel, const std::string& what) {
  if (rel.empty()) throw Error("report: " + what + " has an empty path");
  if (fs::path(rel).is_absolute() || rel.find("://") != std::string::npos) {
    throw Error("report: " + what + " \"" + rel + "\" must be a path relative to the page");
  }
}

// inline, so the page needs nothing but its own folder
constexpr const char* kStyle = R"css(
:root { --fg: #1d1d1f; --muted: #5f6368; --line: #d9dce1; --head: #f3f5f8; --accent: #1f77b4; }
* { box-sizing: border-box; }
body { margin: 0; color: var(--fg); background: #fff;
  font: 15px/1.5 -apple-system, "Segoe UI", "DejaVu Sans", Roboto, Helvetica, Arial, sans-serif; }
main { max-width: 1180px; margin: 0 auto; padding: 24px 28px 64px; }
h1 { font-size: 1.7em; margin: 0.2em 0 0.6em; }
h2 { font-size: 1.3em; margin: 2em 0 0.6em; padding-bottom: 0.2em; border-bottom: 1px solid var(--line); }
nav.fdb-contents { font-size: 0.92em; color: var(--muted); margin-bottom: 1.5em; }
nav.fdb-contents a { margin-right: 1.1em; }
a { color: var(--accent); text-decoration: none; }
a:hover { text-decoration: underline; }
.fdb-table-wrap { overflow-x: auto; margin: 1.2em 0 2em; }
table.fdb-table { border-collapse: collapse; font-size: 0.9em; font-variant-numeric: tabular-nums; }
table.fdb-table caption { caption-side: top; text-align: left; padding-bottom: 0.5em; }
table.fdb-table caption .fdb-title { display: block; font-weight: 600; font-size: 1.05em; }
table.fdb-table caption .fdb-caption { display: block; color: var(--muted); font-size: 0.92em; }
table.fdb-table th, table.fdb-table td { padding: 4px 10px; border-bottom: 1px solid var(--line); white-space: nowrap; }
table.fdb-table thead th { background: var(--head); font-weight: 600; text-align: center; }
table.fdb-table thead tr.fdb-group th:not(.fdb-empty) { border-bottom: 2px solid #b9bec6; }
table.fdb-table tbody tr:nth-child(even) { background: #fafbfc; }
table.fdb-table tbody tr:hover { background: #eef4fb; }
table.fdb-table td { text-align: left; }
table.fdb-table td.num { text-align: right; }
table.fdb-table td.has-note { text-decoration: underline dotted #999; cursor: help; }
table.fdb-table tfoot td { color: var(--muted); font-size: 0.9em; border-bottom: none; white-space: normal; }
.fdb-links { font-size: 0.85em; color: var(--muted); margin: 0.4em 0 0; }
.fdb-links a { margin-left: 0.5em; }
figure { margin: 1.5em 0 2.2em; }
figure img { max-width: 100%; height: auto; border: 1px solid var(--line); border-radius: 4px; }
figcaption { color: var(--muted); font-size: 0.92em; margin-top: 0.4em; }
.fdb-pair { display: flex; flex-wrap: wrap; gap: 16px; align-items: flex-start; }
.fdb-pair video { width: 320px; max-width: 100%; background: #000; border-radius: 4px; }
.fdb-pair img { flex: 1 1 480px; min-width: 0; }
pre.fdb-provenance { background: #f6f8fa; border: 1px solid var(--line); border-radius: 4px;
  padding: 12px 14px; overflow-x: auto; font-size: 0.85em; }
footer { margin-top: 3em; color: var(--muted); font-size: 0.85em; }
)css";

// After load: broken images at once, videos once each has loaded its metadata or failed (or
// 5 s passed). Results go on <body> for scripts/check-report.sh.
constexpr const char* kScript = R"js(
(function () {
  'use strict';
  function settle(video) {
    return new Promise(function (resolve) {
      if (video.readyState >= 1 || video.error || video.networkState === 3) { resolve(); return; }
      var timer = setTimeout(resolve, 5000);
      function done() { clearTimeout(timer); resolve(); }
      video.addEventListener('loadedmetadata', done, { once: true });
      // a failing <source> fires its own error, seen here in the capture phase
      video.addEventListener('error', done, { once: true, capture: true });
    });
  }
  window.addEventListener('load', function () {
    var broken = [];
    var images = Array.prototype.slice.call(document.images);
    var badImages = images.filter(function (img) { return !img.complete || img.naturalWidth === 0; });
    badImages.forEach(function (img) { broken.push(img.getAttribute('src')); });
    var videos = Array.prototype.slice.call(document.querySelectorAll('video'));
    Promise.all(videos.map(settle)).then(function () {
      var badVideos = videos.filter(function (v) {
        return !!v.error || v.readyState === 0 || v.networkState === 3 || v.videoWidth === 0;
      });
      badVideos.forEach(function (v) {
        var s = v.querySelector('source');
        broken.push(s ? s.getAttribute('src') : v.currentSrc);
      });
      var probe = document.createElement('video');
      var b = document.body.dataset;
      b.brokenImages = String(badImages.length);
      b.brokenVideos = String(badVideos.length);
      b.brokenSrcs = broken.join(' ');
      b.h264 = probe.canPlayType('video/mp4; codecs="avc1.42E01E"') || 'no';
      b.tables = String(document.querySelectorAll('table.fdb-table').length);
      b.checked = '1';
    });
  });
})();
)js";

}  // namespace

Report::Report(std::string title) : title_(std::move(title)) {}

void Report::Section(const std::string& id, const std::string& heading) {
  if (id.empty()) throw Error("report: section \"" + heading + "\" has an empty id");
  for (const auto& s : sections_) {
    if (s.first == id) throw Error("report: two sections have the id \"" + id + "\"");
  }
  sections_.emplace_back(id, heading);
  body_ += "<h2 id=\"" + HtmlEscape(id) + "\">" + HtmlEscape(heading) + "</h2>\n";
}

void Report::Paragraph(const std::string& text) { body_ += "<p>" + HtmlEscape(text) + "</p>\n"; }

void Report::AddTable(const Table& t) {
  const std::string html = ToHtml(t);  // validates the table
  if (std::find(table_ids_.begin(), table_ids_.end(), t.id) != table_ids_.end()) {
    throw Error("report: table \"" + t.id + "\" is added twice");
  }
  table_ids_.push_back(t.id);
  body_ += "<div class=\"fdb-table-wrap\">\n" + html + "<p class=\"fdb-links\">Download:";
  for (const char* ext : {"md", "tex", "csv", "json"}) {
    const std::string rel = "tables/" + t.id + "." + ext;
    references_.push_back(rel);
    body_ += " <a href=\"" + UrlAttr(rel) + "\">" + ext + "</a>";
  }
  body_ += "</p>\n</div>\n";
}

void Report::AddFigure(const std::string& rel_png, const std::string& caption) {
  CheckRelative(rel_png, "figure");
  references_.push_back(rel_png);
  body_ += "<figure class=\"fdb-figure\">\n<img src=\"" + UrlAttr(rel_png) + "\" alt=\"" +
           HtmlEscape(caption) + "\">\n<figcaption>" + HtmlEscape(caption) + "</figcaption>\n</figure>\n";
}

void Report::AddVideo(const std::string& rel_mp4, const std::string& rel_curve_png,
                      const std::string& caption) {
  CheckRelative(rel_mp4, "video");
  CheckRelative(rel_curve_png, "score curve");
  references_.push_back(rel_mp4);
  references_.push_back(rel_curve_png);
  body_ += "<figure class=\"fdb-video\">\n<div class=\"fdb-pair\">\n"
           "<video controls muted preload=\"metadata\"><source src=\"" +
           UrlAttr(rel_mp4) + "\" type=\"video/mp4\"></video>\n<img src=\"" +
           UrlAttr(rel_curve_png) + "\" alt=\"score curve: " + HtmlEscape(caption) +
           "\">\n</div>\n<figcaption>" + HtmlEscape(caption) + "</figcaption>\n</figure>\n";
}

void Report::Provenance(const nlohmann::json& provenance) {
  std::string text;
  try {
    text = provenance.dump(2);
  } catch (const nlohmann::json::exception& e) {
    throw Error(std::string("report: provenance cannot be written as JSON: ") + e.what());
  }
  body_ += "<h2 id=\"provenance\">Provenance</h2>\n<pre class=\"fdb-provenance\">" + HtmlEscape(text) +
           "</pre>\n";
}

void Report::Write(const std::string& path) const {
  // nothing is written while a referenced file is missing
  const fs::path page(path);
  const fs::path dir = page.has_parent_path() ? page.parent_path() : fs::path(".");
  for (const auto& rel : references_) {
    std::error_code ec;
    if (!fs::is_regular_file(dir / rel, ec)) {
      throw Error(path + ": the page links " + rel + ", but " + (dir / rel).string() +
                  " does not exist");
    }
  }
  std::string html = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
                     "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
                     "<title>" + HtmlEscape(title_) + "</title>\n<style>" + kStyle + "</style>\n"
                     "</head>\n<body>\n<main>\n<h1>" + HtmlEscape(title_) + "</h1>\n";
  if (!sections_.empty()) {
    html += "<nav class=\"fdb-contents\">";
    for (const auto& [id, heading] : sections_) {
      html += "<a href=\"#" + HtmlEscape(id) + "\">" + HtmlEscape(heading) + "</a>";
    }
    html += "</nav>\n";
  }
  html += body_;
  html += "<footer>Generated by fdbench.</footer>\n</main>\n<script>" + std::string(kScript) +
          "</script>\n</body>\n</html>\n";
  core::WriteFileAtomic(path, html);
}

}  // namespace fdb::bench
