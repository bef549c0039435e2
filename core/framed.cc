#include "core/framed.h"

#include <cstring>

#include "core/error.h"
#include "core/files.h"

namespace fdb::core {

using json = nlohmann::json;

void WriteFramed(const std::string& path, const char* magic, json header, const std::string& bin) {
  header["binary_bytes"] = bin.size();
  header["checksum_fnv1a64"] = std::to_string(Fnv1a64(bin.data(), bin.size()));
  const std::string h = header.dump();
  WriteFileAtomic(path, magic + std::to_string(h.size()) + "\n" + h + "\n" + bin);
}

void Framed::TakeFloats(size_t i, size_t n, float* out) const {
  FDB_CHECK(offset + (i + n) * sizeof(float) <= all.size());
  std::memcpy(out, all.data() + offset + i * sizeof(float), n * sizeof(float));
}

Framed ReadFramed(const std::string& path, const char* magic, const char* what,
                  const std::function<void(const std::string&)>& fail) {
  Framed f;
  f.all = ReadFile(path);  // throws naming the path
  const std::string& all = f.all;
  const size_t ml = std::strlen(magic);
  if (all.compare(0, ml, magic) != 0) fail(std::string("not a ") + what + " (bad magic)");
  const size_t nl = all.find('\n', ml);
  if (nl == std::string::npos) fail("truncated header");
  size_t hlen = 0;
  try {
    hlen = std::stoull(all.substr(ml, nl - ml));
  } catch (...) {
    fail("bad header length");
  }
  if (hlen > all.size() || nl + 1 + hlen + 1 > all.size()) fail("truncated header");
  try {
    f.header = json::parse(all.substr(nl + 1, hlen));
    f.offset = nl + 1 + hlen + 1;
    const size_t bytes = f.header.at("binary_bytes").get<size_t>();
    if (all.size() != f.offset + bytes)
      fail("payload is " + std::to_string(all.size() - f.offset) + " bytes, expected " +
           std::to_string(bytes) + " (truncated or corrupted)");
    if (f.header.at("checksum_fnv1a64").get<std::string>() !=
        std::to_string(Fnv1a64(all.data() + f.offset, bytes)))
      fail("checksum mismatch (corrupted weights)");
  } catch (const json::exception& e) {
    fail(std::string("corrupt JSON header: ") + e.what());
  }
  return f;
}

void PutFloats(std::string& bin, const float* p, size_t n) {
  bin.append(reinterpret_cast<const char*>(p), n * sizeof(float));
}

}  // namespace fdb::core
