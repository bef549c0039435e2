#include "core/files.h"

#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>

#include "core/error.h"

namespace fdb::core {

namespace fs = std::filesystem;

std::string TempSuffix() {
  std::random_device rd;
  const uint64_t x =
      (static_cast<uint64_t>(rd()) << 32) ^ rd() ^ (static_cast<uint64_t>(::getpid()) << 16);
  char buf[20];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(x));
  return buf;
}

std::string FreeSpaceNote(const std::string& path) {
  std::error_code ec;
  fs::path dir = fs::path(path).parent_path();
  if (dir.empty()) dir = ".";
  const fs::space_info s = fs::space(dir, ec);
  return ec ? std::string() : std::to_string(s.available) + " bytes free on its filesystem";
}

std::string WriteFailure(const std::string& path, size_t bytes, int err) {
  const std::string free = FreeSpaceNote(path);
  return path + ": write failed: " + std::strerror(err) + " (wanted " + std::to_string(bytes) + " bytes" +
         (free.empty() ? "" : "; " + free) + ")";
}

void WriteFileAtomic(const std::string& path, const std::string& bytes) {
  const fs::path p(path);
  std::error_code ec;
  if (p.has_parent_path()) {
    fs::create_directories(p.parent_path(), ec);
    if (ec) throw Error(path + ": cannot create its folder: " + ec.message());
  }
  const fs::path tmp = p.parent_path() / (".tmp_" + p.filename().string() + "_" + TempSuffix());
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw Error(path + ": cannot open for writing: " + std::strerror(errno));
  const bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  int err = ok ? 0 : errno;
  const bool closed = std::fclose(f) == 0;
  if (!closed && ok) err = errno;
  if (!ok || !closed) {
    fs::remove(tmp, ec);
    throw Error(WriteFailure(path, bytes.size(), err));
  }
  fs::rename(tmp, p, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw Error(path + ": cannot rename into place: " + ec.message());
  }
}

std::string ReadFile(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw Error(path + ": cannot open: " + std::strerror(errno));
  std::string out;
  char buf[1 << 16];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof(buf), f)) > 0) out.append(buf, n);
  const bool err = std::ferror(f);
  std::fclose(f);
  if (err) throw Error(path + ": read failed");
  return out;
}

uint64_t Fnv1a64(const char* p, size_t n) {
  uint64_t h = 1469598103934665603ull;
  for (size_t i = 0; i < n; ++i) h = (h ^ uint8_t(p[i])) * 1099511628211ull;
  return h;
}

std::string HashHex(const std::string& s) { return HashHex(s.data(), s.size()); }

std::string HashHex(const char* p, size_t n) {
  const uint64_t h = Fnv1a64(p, n);
  char buf[20];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace fdb::core
