// Result tables (issue 6): one Table of rows is written as Markdown, LaTeX, CSV, JSON and an
// HTML fragment, so every format shows the same numbers. Columns carry a header path (group
// labels, outermost first, the leaf last), e.g. {"openvla (SR 51%)", "seen", "bACC"}; writers
// that support spans (LaTeX, HTML) merge equal neighbouring group labels.
#pragma once

#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace fdb::bench {

struct Cell {
  std::string text;  // as shown, e.g. "71.3 ± 2.1", "skipped", "error"
  double mean = std::numeric_limits<double>::quiet_NaN();  // the number behind it, if any
  double sd = std::numeric_limits<double>::quiet_NaN();
  std::string note;  // e.g. the skip reason or the error message (JSON, HTML title, footnotes)
};

// A number as "m ± s" with `digits` decimals (s NaN: "m"; m NaN: "–").
Cell NumberCell(double mean, double sd = std::numeric_limits<double>::quiet_NaN(), int digits = 1);
Cell TextCell(const std::string& text, const std::string& note = "");

struct Column {
  std::vector<std::string> path;  // group labels then the leaf label; all columns same depth
};

struct Table {
  std::string id;       // file stem under results/tables/, e.g. "table1_libero10"
  std::string title;    // e.g. "Table 1: LIBERO-10 (openvla, pi0 stand-ins)"
  std::string caption;  // what it ran: preset, seeds, episode counts, epochs
  std::vector<Column> columns;
  std::vector<std::vector<Cell>> rows;  // each row has columns.size() cells
  std::vector<std::string> notes;       // footnotes (skip reasons, errors, caveats)
  // machine-readable extras, JSON only: null, or an array with one entry per row (the main
  // tables put the field's metrics there, so the Markdown keeps the paper's columns)
  nlohmann::json extra;
};

// Throws fdb::Error naming the table when a row's size differs from the columns' or the column
// paths have different depths.
void ValidateTable(const Table& t);

std::string ToMarkdown(const Table& t);   // pipe table; header = path joined with " / "
std::string ToLatex(const Table& t);      // booktabs tabular with \multicolumn group rows
std::string ToCsv(const Table& t);        // RFC 4180 quoting; header = path joined with " / "
nlohmann::json ToJson(const Table& t);    // {id, title, caption, columns, rows:[[{text,mean,sd,note}]], notes[, extra]}
Table TableFromJson(const nlohmann::json& j);  // inverse of ToJson; fdb::Error on bad input
std::string ToHtml(const Table& t);       // <table id="ID" class="fdb-table"> with <caption>, escaped

// Text and attribute escaping for HTML (& < > " '), shared with the report page.
std::string HtmlEscape(const std::string& s);

// Writes dir/ID.md, dir/ID.tex, dir/ID.csv and dir/ID.json, each atomically.
void WriteTable(const Table& t, const std::string& dir);

}  // namespace fdb::bench
