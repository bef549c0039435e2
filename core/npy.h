// A small reader/writer for numpy's .npy format 1.0: little-endian float32, int32 and uint8
// (camera images) in C order, the only kinds the dataset schema uses.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace fdb::core {

enum class NpyDtype { kFloat32, kInt32, kUInt8 };
int NpyItemSize(NpyDtype dtype);  // bytes per element: 4, 4, 1

struct NpyArray {
  NpyDtype dtype = NpyDtype::kFloat32;
  std::vector<int64_t> shape;
  std::vector<float> f32;    // filled when dtype == kFloat32
  std::vector<int32_t> i32;  // filled when dtype == kInt32
  std::vector<uint8_t> u8;   // filled when dtype == kUInt8
};

// Bytes of a complete .npy file (header padded to a multiple of 64 bytes, as numpy writes).
std::string EncodeNpy(NpyDtype dtype, const std::vector<int64_t>& shape, const void* data);
// Parses a complete .npy file; `name` is used in error messages. Throws fdb::Error on bad
// magic, version, header, dtype, fortran order or truncated / oversized data.
NpyArray DecodeNpy(const std::string& bytes, const std::string& name);

void WriteNpyF32(const std::string& path, const std::vector<int64_t>& shape, const float* data);
void WriteNpyI32(const std::string& path, const std::vector<int64_t>& shape, const int32_t* data);
void WriteNpyU8(const std::string& path, const std::vector<int64_t>& shape, const uint8_t* data);
NpyArray ReadNpy(const std::string& path);  // throws fdb::Error naming `path`

// The header of a .npy file: dtype, shape and where the data starts.
struct NpyHeader {
  NpyDtype dtype = NpyDtype::kFloat32;
  std::vector<int64_t> shape;
  uint64_t data_offset = 0;  // bytes before the data
};
// Reads and validates the header of the .npy file open as `fd`, of file_size bytes in all,
// without reading its data (for memory-mapped readers). The same checks as DecodeNpy: bad
// magic, version, header, dtype, fortran order, truncated or oversized data give an
// fdb::Error naming `name`; uint8 is refused here too (the memory-mapped readers take float32
// and int32 only).
NpyHeader ReadNpyHeader(int fd, uint64_t file_size, const std::string& name);

}  // namespace fdb::core
