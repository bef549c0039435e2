#include "core/error.h"

#include <cstdio>
#include <cstdlib>

namespace fdb::core::detail {

void CheckFailed(const char* expr, const char* file, int line, const std::string& msg) {
  // one write so that lines from several threads do not interleave
  std::string text =
      "FDB_CHECK failed: " + std::string(expr) + " at " + file + ":" + std::to_string(line);
  if (!msg.empty()) text += ": " + msg;
  text += "\n";
  std::fputs(text.c_str(), stderr);
  std::fflush(stderr);
  std::abort();
}

}  // namespace fdb::core::detail
