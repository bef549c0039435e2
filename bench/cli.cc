#include "bench/cli.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/error.h"

namespace fdb::bench {

Args::Args(const std::string& command, const std::vector<OptionSpec>& specs, int argc,
           const char* const* argv, int first)
    : command_(command) {
  for (int i = first; i < argc; ++i) {
    std::string a = argv[i];
    if (a.rfind("--", 0) != 0) {
      positional_.push_back(a);
      continue;
    }
    std::string name = a.substr(2), value;
    if (auto eq = name.find('='); eq != std::string::npos) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
    }
    const OptionSpec* spec = nullptr;
    for (const OptionSpec& s : specs) {
      if (s.name == name) spec = &s;
    }
    if (!spec) {
      std::string msg = "unknown option --";  // appended piecewise: GCC 12 -Wrestrict bug
      msg += name;
      msg += " for 'fdbench " + command + "'\n";
      msg += Usage(command, specs);
      throw Error(msg);
    }
    if (spec->takes_value && value.empty()) {
      if (i + 1 >= argc) throw Error("option --" + name + " needs a value");
      value = argv[++i];
    }
    if (!spec->takes_value) value.assign(1, '1');  // not = "1": GCC 12 -Wrestrict false positive
    values_[name] = value;
    all_[name].push_back(value);
  }
}

std::vector<std::string> Args::All(const std::string& name) const {
  auto it = all_.find(name);
  return it == all_.end() ? std::vector<std::string>{} : it->second;
}

std::string Args::Str(const std::string& name, const std::string& fallback) const {
  auto it = values_.find(name);
  return it == values_.end() ? fallback : it->second;
}

int Args::Int(const std::string& name, int fallback) const {
  auto it = values_.find(name);
  if (it == values_.end()) return fallback;
  try {
    size_t pos = 0;
    long v = std::stol(it->second, &pos);
    if (pos != it->second.size() || v < INT32_MIN || v > INT32_MAX) throw std::invalid_argument("");
    return static_cast<int>(v);
  } catch (const std::exception&) {
    throw Error("option --" + name + " expects an integer, got '" + it->second + "'");
  }
}

uint64_t Args::U64(const std::string& name, uint64_t fallback) const {
  auto it = values_.find(name);
  if (it == values_.end()) return fallback;
  try {
    size_t pos = 0;
    if (!it->second.empty() && it->second[0] == '-') throw std::invalid_argument("");
    unsigned long long v = std::stoull(it->second, &pos);
    if (pos != it->second.size()) throw std::invalid_argument("");
    return v;
  } catch (const std::exception&) {
    throw Error("option --" + name + " expects a non-negative integer, got '" + it->second + "'");
  }
}

double Args::Double(const std::string& name, double fallback) const {
  auto it = values_.find(name);
  if (it == values_.end()) return fallback;
  try {
    size_t pos = 0;
    const double v = std::stod(it->second, &pos);
    if (pos != it->second.size() || !std::isfinite(v)) throw std::invalid_argument("");
    return v;
  } catch (const std::exception&) {
    throw Error("option --" + name + " expects a number, got '" + it->second + "'");
  }
}

std::vector<int> Args::IntList(const std::string& name) const {
  std::vector<int> out;
  auto it = values_.find(name);
  if (it == values_.end()) return out;
  std::stringstream ss(it->second);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      size_t pos = 0;
      int v = std::stoi(item, &pos);
      if (pos != item.size()) throw std::invalid_argument("");
      out.push_back(v);
    } catch (const std::exception&) {
      throw Error("option --" + name + " expects integers separated by commas, got '" + it->second + "'");
    }
  }
  return out;
}

std::vector<std::string> Args::StrList(const std::string& name) const {
  std::vector<std::string> out;
  auto it = values_.find(name);
  if (it == values_.end()) return out;
  const std::string& list = it->second;
  size_t start = 0;
  while (start <= list.size()) {
    const size_t comma = std::min(list.find(',', start), list.size());
    if (comma == start) throw Error("option --" + name + " has an empty item in '" + list + "'");
    out.push_back(list.substr(start, comma - start));
    start = comma + 1;
  }
  return out;
}

std::string Usage(const std::string& command, const std::vector<OptionSpec>& specs) {
  std::ostringstream o;
  o << "usage: fdbench " << command << " [options]\n";
  for (const OptionSpec& s : specs) {
    o << "  --" << s.name << (s.takes_value ? " VALUE" : "") << "\t" << s.help << "\n";
  }
  return o.str();
}

}  // namespace fdb::bench
