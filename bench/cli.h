// Command-line parsing for fdbench: `--name value` and `--flag` options, checked against the
// command's list; unknown options, missing values and malformed numbers are fdb::Errors that
// name the option.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace fdb::bench {

struct OptionSpec {
  std::string name;  // without the leading dashes
  bool takes_value = true;
  std::string help;
};

class Args {
 public:
  // Parses argv[first..argc) for `command`; positional arguments are kept in order.
  Args(const std::string& command, const std::vector<OptionSpec>& specs, int argc,
       const char* const* argv, int first);
  bool Has(const std::string& name) const { return values_.count(name) > 0; }
  std::string Str(const std::string& name, const std::string& fallback) const;
  int Int(const std::string& name, int fallback) const;
  uint64_t U64(const std::string& name, uint64_t fallback) const;
  double Double(const std::string& name, double fallback) const;  // finite
  std::vector<int> IntList(const std::string& name) const;  // "0,3,5"
  // "a,b,c"; empty when the option is absent, an error naming it for an empty item ("a,,b")
  std::vector<std::string> StrList(const std::string& name) const;
  // every value of a repeatable option, in command-line order (Str gives the last)
  std::vector<std::string> All(const std::string& name) const;
  const std::vector<std::string>& positional() const { return positional_; }

 private:
  std::string command_;
  std::map<std::string, std::string> values_;
  std::map<std::string, std::vector<std::string>> all_;
  std::vector<std::string> positional_;
};

std::string Usage(const std::string& command, const std::vector<OptionSpec>& specs);

}  // namespace fdb::bench
