// Framed binary files (detectors, training checkpoints, policy weights): a magic line, the JSON
// header's length, the header, a newline, then a binary payload of float32 values. The header
// records the payload's size and its FNV-1a checksum, so a truncated or corrupted file is
// rejected before anything reads it. Written atomically (core/files.h).
#pragma once

#include <cstddef>
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

namespace fdb::core {

// Adds "binary_bytes" and "checksum_fnv1a64" to header and writes path atomically.
void WriteFramed(const std::string& path, const char* magic, nlohmann::json header,
                 const std::string& bin);

struct Framed {
  nlohmann::json header;
  std::string all;
  size_t offset = 0;  // of the payload in `all`
  size_t payload_bytes() const { return all.size() - offset; }
  // copies n floats of the payload (which may be unaligned) starting at float index i
  void TakeFloats(size_t i, size_t n, float* out) const;
};

// Reads and checks a framed file; `fail` (which must throw) is called with the reason: bad
// magic ("not a <what>"), a truncated or unparsable header, a payload of the wrong size or
// with the wrong checksum. A missing file throws fdb::Error naming the path.
Framed ReadFramed(const std::string& path, const char* magic, const char* what,
                  const std::function<void(const std::string&)>& fail);

// appends n floats to a payload
void PutFloats(std::string& bin, const float* p, size_t n);

}  // namespace fdb::core
