// Two tiers of errors (STYLE.md 7): fdb::Error reports bad user input and is caught at the
// edge (fdbench prints it and exits non-zero); FDB_CHECK guards internal invariants and aborts.
#pragma once

#include <stdexcept>
#include <string>

namespace fdb {

// Bad user input: a missing or corrupt file, bad JSON, a wrong shape, NaN, an unknown option.
// The message names the input and what is wrong with it.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

namespace core::detail {
[[noreturn]] void CheckFailed(const char* expr, const char* file, int line, const std::string& msg);
}  // namespace core::detail

}  // namespace fdb

// Always-on invariant check (not compiled out in Release): aborts with file and line.
#define FDB_CHECK(cond)                                                          \
  do {                                                                           \
    if (!(cond)) ::fdb::core::detail::CheckFailed(#cond, __FILE__, __LINE__, ""); \
  } while (0)
#define FDB_CHECK_MSG(cond, msg)                                                    \
  do {                                                                              \
    if (!(cond)) ::fdb::core::detail::CheckFailed(#cond, __FILE__, __LINE__, (msg)); \
  } while (0)
