// Small file helpers shared by every module that publishes outputs: write to a temporary name
// in the same folder, then rename into place, so a killed run never leaves a partial file.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace fdb::core {

// Writes `bytes` to path atomically (temp file + rename). Creates missing parent folders.
// Throws fdb::Error naming the path.
void WriteFileAtomic(const std::string& path, const std::string& bytes);

// The message of a write that failed with errno `err`: the path, the reason, the bytes the write
// wanted and the space left on the path's filesystem, e.g. "D/x.npy: write failed: No space left
// on device (wanted 1048704 bytes; 4096 bytes free on its filesystem)".
std::string WriteFailure(const std::string& path, size_t bytes, int err);
// "4096 bytes free on its filesystem" for path's folder ("" when that cannot be told)
std::string FreeSpaceNote(const std::string& path);

// Reads a whole file; throws fdb::Error naming the path when it cannot be read.
std::string ReadFile(const std::string& path);

// A 16-hex-digit random suffix for temporary names (not a seeded stream: names only).
std::string TempSuffix();

// FNV-1a 64-bit hash of n bytes (file checksums).
uint64_t Fnv1a64(const char* p, size_t n);

// FNV-1a 64-bit hash of a string, as 16 hex digits (cache keys).
std::string HashHex(const std::string& s);
// the same of n bytes where they lie (no copy into a string)
std::string HashHex(const char* p, size_t n);

}  // namespace fdb::core
