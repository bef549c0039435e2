#include "bench/table.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "core/error.h"
#include "core/files.h"

namespace fdb::bench {

namespace {

using nlohmann::json;

// A run of neighbouring columns that share one group label at some level (and every label
// above it, so a span never crosses a parent's boundary).
struct Span {
  size_t first = 0, count = 0;
  std::string label;
};

std::vector<Span> GroupSpans(const Table& t, size_t level) {
  std::vector<Span> spans;
  for (size_t c = 0; c < t.columns.size(); ++c) {
    const auto& path = t.columns[c].path;
    bool joins = !spans.empty();
    if (joins) {
      const auto& prev = t.columns[c - 1].path;
      for (size_t l = 0; l <= level && joins; ++l) joins = prev[l] == path[l];
    }
    if (joins) {
      ++spans.back().count;
    } else {
      spans.push_back({c, 1, path[level]});
    }
  }
  return spans;
}

size_t Depth(const Table& t) { return t.columns.empty() ? 0 : t.columns[0].path.size(); }

std::string JoinPath(const std::vector<std::string>& path) {
  std::string out;
  for (const auto& p : path) {
    if (p.empty()) continue;
    if (!out.empty()) out += " / ";
    out += p;
  }
  return out;
}

// cells, headers and titles are one line in every format
std::string OneLine(const std::string& s) {
  std::string out = s;
  for (char& c : out) {
    if (c == '\n' || c == '\r' || c == '\t') c = ' ';
  }
  return out;
}

// -- Markdown -------------------------------------------------------------------------------

std::string MarkdownCell(const std::string& s) {
  std::string out;
  for (char c : OneLine(s)) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

// -- LaTeX ----------------------------------------------------------------------------------

std::string LatexEscape(const std::string& s) {
  std::string out;
  const std::string in = OneLine(s);
  for (size_t i = 0; i < in.size(); ++i) {
    const char c = in[i];
    // the two non-ASCII characters NumberCell produces get their LaTeX spelling
    if (in.compare(i, 2, "\xC2\xB1") == 0) {  // ±
      out += "$\\pm$";
      ++i;
      continue;
    }
    if (in.compare(i, 3, "\xE2\x80\x93") == 0) {  // en dash
      out += "--";
      i += 2;
      continue;
    }
    if (in.compare(i, 3, "\xE2\x80\x94") == 0) {  // em dash
      out += "---";
      i += 2;
      continue;
    }
    switch (c) {
      case '\\': out += "\\textbackslash{}"; break;
      case '&': case '%': case '$': case '#': case '_': case '{': case '}':
        out += '\\';
        out += c;
        break;
      case '~': out += "\\textasciitilde{}"; break;
      case '^': out += "\\textasciicircum{}"; break;
      case '<': out += "\\textless{}"; break;
      case '>': out += "\\textgreater{}"; break;
      case '|': out += "\\textbar{}"; break;
      default: out += c;
    }
  }
  return out;
}

// -- CSV ------------------------------------------------------------------------------------

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

// -- JSON -----------------------------------------------------------------------------------

json NumberOrNull(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

[[noreturn]] void BadJson(const std::string& where, const std::string& what) {
  throw Error("table JSON: " + where + ": " + what);
}

std::string StringField(const json& j, const char* key, const std::string& where, bool required) {
  const auto it = j.find(key);
  if (it == j.end()) {
    if (required) BadJson(where, std::string("missing \"") + key + "\"");
    return "";
  }
  if (!it->is_string()) BadJson(where, std::string("\"") + key + "\" is not a string");
  return it->get<std::string>();
}

double NumberField(const json& j, const char* key, const std::string& where) {
  const auto it = j.find(key);
  if (it == j.end() || it->is_null()) return std::numeric_limits<double>::quiet_NaN();
  if (!it->is_number()) BadJson(where, std::string("\"") + key + "\" is not a number or null");
  return it->get<double>();
}

void RejectUnknownKeys(const json& j, std::initializer_list<const char*> keys,
                       const std::string& where) {
  for (const auto& [k, v] : j.items()) {
    bool known = false;
    for (const char* key : keys) known = known || k == key;
    if (!known) BadJson(where, "unknown key \"" + k + "\"");
  }
}

std::vector<std::string> StringArray(const json& j, const std::string& where) {
  if (!j.is_array()) BadJson(where, "is not an array");
  std::vector<std::string> out;
  for (size_t i = 0; i < j.size(); ++i) {
    if (!j[i].is_string()) BadJson(where + "[" + std::to_string(i) + "]", "is not a string");
    out.push_back(j[i].get<std::string>());
  }
  return out;
}

}  // namespace

Cell NumberCell(double mean, double sd, int digits) {
  Cell c;
  c.mean = mean;
  c.sd = sd;
  if (std::isnan(mean)) {
    c.text = "\xE2\x80\x93";  // en dash: no number
    return c;
  }
  char buf[96];
  if (std::isnan(sd)) {
    std::snprintf(buf, sizeof(buf), "%.*f", digits, mean);
  } else {
    std::snprintf(buf, sizeof(buf), "%.*f \xC2\xB1 %.*f", digits, mean, digits, sd);
  }
  c.text = buf;
  return c;
}

Cell TextCell(const std::string& text, const std::string& note) {
  Cell c;
  c.text = text;
  c.note = note;
  return c;
}

void ValidateTable(const Table& t) {
  const std::string name = "table \"" + t.id + "\"";
  if (t.id.empty()) throw Error("table \"" + t.title + "\" has an empty id");
  for (char c : t.id) {
    const bool ok = std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
    if (!ok) throw Error(name + ": id may only hold letters, digits, '_', '-' and '.'");
  }
  if (t.columns.empty()) throw Error(name + " has no columns");
  if (!t.extra.is_null() && (!t.extra.is_array() || t.extra.size() != t.rows.size()))
    throw Error(name + ": extra: an array with one entry per row (" + std::to_string(t.rows.size()) + ")");
  const size_t depth = t.columns[0].path.size();
  for (size_t c = 0; c < t.columns.size(); ++c) {
    const size_t d = t.columns[c].path.size();
    if (d == 0) throw Error(name + ": column " + std::to_string(c) + " has an empty header path");
    if (d != depth) {
      throw Error(name + ": column " + std::to_string(c) + " has a header path of depth " +
                  std::to_string(d) + ", column 0 of depth " + std::to_string(depth));
    }
  }
  for (size_t r = 0; r < t.rows.size(); ++r) {
    if (t.rows[r].size() != t.columns.size()) {
      throw Error(name + ": row " + std::to_string(r) + " has " + std::to_string(t.rows[r].size()) +
                  " cells for " + std::to_string(t.columns.size()) + " columns");
    }
  }
}

std::string ToMarkdown(const Table& t) {
  ValidateTable(t);
  std::string out;
  if (!t.title.empty()) out += "**" + MarkdownCell(t.title) + "**\n\n";
  if (!t.caption.empty()) out += MarkdownCell(t.caption) + "\n\n";
  out += "|";
  for (const auto& col : t.columns) out += " " + MarkdownCell(JoinPath(col.path)) + " |";
  // the first column names the row (left), the rest hold numbers (right)
  out += "\n|";
  for (size_t c = 0; c < t.columns.size(); ++c) out += c == 0 ? " :--- |" : " ---: |";
  out += "\n";
  for (const auto& row : t.rows) {
    out += "|";
    for (const auto& cell : row) out.append(" ").append(MarkdownCell(cell.text)).append(" |");
    out += "\n";
  }
  if (!t.notes.empty()) {
    out += "\n";
    for (const auto& n : t.notes) out += "- " + MarkdownCell(n) + "\n";
  }
  return out;
}

std::string ToLatex(const Table& t) {
  ValidateTable(t);
  const size_t n = t.columns.size();
  const size_t depth = Depth(t);
  std::string out = "% " + LatexEscape(t.id) + " (generated by fdbench; needs \\usepackage{booktabs})\n";
  out += "\\begin{table}[t]\n\\centering\n";
  if (!t.title.empty()) out += "\\caption{" + LatexEscape(t.title) + "}\n";
  out += "\\label{tab:" + t.id + "}\n";
  out += "\\begin{tabular}{l" + std::string(n - 1, 'r') + "}\n\\toprule\n";
  // group rows: one \multicolumn per run of equal labels, a \cmidrule under each named run
  for (size_t level = 0; level + 1 < depth; ++level) {
    const auto spans = GroupSpans(t, level);
    std::string rules;
    for (size_t s = 0; s < spans.size(); ++s) {
      const Span& sp = spans[s];
      if (s > 0) out += " & ";
      if (sp.label.empty()) {
        for (size_t k = 1; k < sp.count; ++k) out += " & ";
        continue;
      }
      out += "\\multicolumn{" + std::to_string(sp.count) + "}{c}{" + LatexEscape(sp.label) + "}";
      if (!rules.empty()) rules += " ";
      rules += "\\cmidrule(lr){" + std::to_string(sp.first + 1) + "-" +
               std::to_string(sp.first + sp.count) + "}";
    }
    out += " \\\\\n";
    if (!rules.empty()) out += rules + "\n";
  }
  for (size_t c = 0; c < n; ++c) {
    if (c > 0) out += " & ";
    out += LatexEscape(t.columns[c].path.back());
  }
  out += " \\\\\n\\midrule\n";
  for (const auto& row : t.rows) {
    for (size_t c = 0; c < n; ++c) {
      if (c > 0) out += " & ";
      out += LatexEscape(row[c].text);
    }
    out += " \\\\\n";
  }
  out += "\\bottomrule\n\\end{tabular}\n";
  if (!t.caption.empty() || !t.notes.empty()) {
    out += "\\par\\smallskip\n{\\footnotesize\n";
    if (!t.caption.empty()) out += LatexEscape(t.caption) + "\\par\n";
    for (const auto& note : t.notes) out += LatexEscape(note) + "\\par\n";
    out += "}\n";
  }
  out += "\\end{table}\n";
  return out;
}

std::string ToCsv(const Table& t) {
  ValidateTable(t);
  // RFC 4180: CRLF line breaks, fields with a comma, quote or line break quoted
  std::string out;
  for (size_t c = 0; c < t.columns.size(); ++c) {
    if (c > 0) out += ",";
    out += CsvField(JoinPath(t.columns[c].path));
  }
  out += "\r\n";
  for (const auto& row : t.rows) {
    for (size_t c = 0; c < row.size(); ++c) {
      if (c > 0) out += ",";
      out += CsvField(row[c].text);
    }
    out += "\r\n";
  }
  return out;
}

json ToJson(const Table& t) {
  ValidateTable(t);
  json columns = json::array();
  for (const auto& col : t.columns) columns.push_back(col.path);
  json rows = json::array();
  for (const auto& row : t.rows) {
    json r = json::array();
    for (const auto& cell : row) {
      r.push_back({{"text", cell.text},
                   {"mean", NumberOrNull(cell.mean)},
                   {"sd", NumberOrNull(cell.sd)},
                   {"note", cell.note}});
    }
    rows.push_back(std::move(r));
  }
  json j = {{"id", t.id},         {"title", t.title}, {"caption", t.caption},
            {"columns", columns}, {"rows", rows},     {"notes", t.notes}};
  if (!t.extra.is_null()) j["extra"] = t.extra;
  return j;
}

Table TableFromJson(const json& j) {
  if (!j.is_object()) BadJson("top level", "is not an object");
  RejectUnknownKeys(j, {"id", "title", "caption", "columns", "rows", "notes", "extra"}, "top level");
  Table t;
  t.id = StringField(j, "id", "top level", true);
  const std::string where = "table \"" + t.id + "\"";
  t.title = StringField(j, "title", where, false);
  t.caption = StringField(j, "caption", where, false);
  if (!j.contains("columns")) BadJson(where, "missing \"columns\"");
  const json& cols = j["columns"];
  if (!cols.is_array()) BadJson(where + " columns", "is not an array");
  for (size_t c = 0; c < cols.size(); ++c) {
    t.columns.push_back({StringArray(cols[c], where + " columns[" + std::to_string(c) + "]")});
  }
  if (!j.contains("rows")) BadJson(where, "missing \"rows\"");
  const json& rows = j["rows"];
  if (!rows.is_array()) BadJson(where + " rows", "is not an array");
  for (size_t r = 0; r < rows.size(); ++r) {
    const std::string rw = where + " rows[" + std::to_string(r) + "]";
    if (!rows[r].is_array()) BadJson(rw, "is not an array");
    std::vector<Cell> row;
    for (size_t c = 0; c < rows[r].size(); ++c) {
      const json& jc = rows[r][c];
      const std::string cw = rw + "[" + std::to_string(c) + "]";
      if (!jc.is_object()) BadJson(cw, "is not an object");
      RejectUnknownKeys(jc, {"text", "mean", "sd", "note"}, cw);
      Cell cell;
      cell.text = StringField(jc, "text", cw, true);
      cell.mean = NumberField(jc, "mean", cw);
      cell.sd = NumberField(jc, "sd", cw);
      cell.note = StringField(jc, "note", cw, false);
      row.push_back(std::move(cell));
    }
    t.rows.push_back(std::move(row));
  }
  if (j.contains("notes")) t.notes = StringArray(j["notes"], where + " notes");
  if (j.contains("extra")) t.extra = j["extra"];
  try {
    ValidateTable(t);
  } catch (const Error& e) {
    BadJson(where, e.what());
  }
  return t;
}

// -- HTML -----------------------------------------------------------------------------------

std::string HtmlEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string ToHtml(const Table& t) {
  ValidateTable(t);
  const size_t n = t.columns.size();
  const size_t depth = Depth(t);
  std::string out = "<table id=\"" + HtmlEscape(t.id) + "\" class=\"fdb-table\">\n";
  if (!t.title.empty() || !t.caption.empty()) {
    out += "<caption>";
    if (!t.title.empty()) out += "<span class=\"fdb-title\">" + HtmlEscape(t.title) + "</span>";
    if (!t.caption.empty()) {
      out += "<span class=\"fdb-caption\">" + HtmlEscape(t.caption) + "</span>";
    }
    out += "</caption>\n";
  }
  out += "<thead>\n";
  for (size_t level = 0; level + 1 < depth; ++level) {
    out += "<tr class=\"fdb-group\">";
    for (const Span& sp : GroupSpans(t, level)) {
      out += "<th";
      if (sp.count > 1) out += " colspan=\"" + std::to_string(sp.count) + "\"";
      if (sp.label.empty()) out += " class=\"fdb-empty\"";
      out.append(">").append(HtmlEscape(sp.label)).append("</th>");
    }
    out += "</tr>\n";
  }
  out += "<tr>";
  for (const auto& col : t.columns) out += "<th>" + HtmlEscape(col.path.back()) + "</th>";
  out += "</tr>\n</thead>\n<tbody>\n";
  for (const auto& row : t.rows) {
    out += "<tr>";
    for (size_t c = 0; c < n; ++c) {
      const Cell& cell = row[c];
      std::string cls = std::isnan(cell.mean) ? "" : "num";
      if (!cell.note.empty()) cls += cls.empty() ? "has-note" : " has-note";
      out += "<td";
      if (!cls.empty()) out += " class=\"" + cls + "\"";
      if (!cell.note.empty()) out += " title=\"" + HtmlEscape(cell.note) + "\"";
      out.append(">").append(HtmlEscape(cell.text)).append("</td>");
    }
    out += "</tr>\n";
  }
  out += "</tbody>\n";
  if (!t.notes.empty()) {
    out += "<tfoot>\n";
    for (const auto& note : t.notes) {
      out += "<tr><td colspan=\"" + std::to_string(n) + "\">" + HtmlEscape(note) + "</td></tr>\n";
    }
    out += "</tfoot>\n";
  }
  out += "</table>\n";
  return out;
}

void WriteTable(const Table& t, const std::string& dir) {
  ValidateTable(t);
  std::string json_text;
  try {
    json_text = ToJson(t).dump(2) + "\n";
  } catch (const json::exception& e) {
    throw Error("table \"" + t.id + "\": cannot write JSON: " + e.what());
  }
  const std::filesystem::path base = std::filesystem::path(dir) / t.id;
  core::WriteFileAtomic(base.string() + ".md", ToMarkdown(t));
  core::WriteFileAtomic(base.string() + ".tex", ToLatex(t));
  core::WriteFileAtomic(base.string() + ".csv", ToCsv(t));
  core::WriteFileAtomic(base.string() + ".json", json_text);
}

}  // namespace fdb::bench
