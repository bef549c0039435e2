#include "core/npy.h"

#include "core/files.h"

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <string_view>

#include <unistd.h>

#include "core/error.h"
#include "core/files.h"

namespace fdb::core {

static_assert(std::endian::native == std::endian::little,
              "the .npy reader/writer assumes a little-endian host");

namespace {

constexpr char kMagic[] = "\x93NUMPY";
constexpr size_t kMagicLen = 6;
constexpr size_t kAlign = 64;
// numpy >= 1.23 leaves room for the growing axis to reach this many digits
constexpr size_t kGrowthAxisMaxDigits = 21;

const char* Descr(NpyDtype dtype) {
  switch (dtype) {
    case NpyDtype::kFloat32: return "<f4";
    case NpyDtype::kInt32: return "<i4";
    case NpyDtype::kUInt8: return "|u1";
  }
  return "?";
}

// python's repr of a shape tuple: "()", "(5,)", "(3, 4)"
std::string ShapeRepr(const std::vector<int64_t>& shape) {
  std::string s = "(";
  for (size_t i = 0; i < shape.size(); ++i) {
    if (i > 0) s += ", ";
    s += std::to_string(shape[i]);
  }
  if (shape.size() == 1) s += ",";
  return s + ")";
}

int64_t CheckedCount(const std::vector<int64_t>& shape, const std::string& name) {
  int64_t n = 1;
  for (int64_t s : shape) {
    if (s < 0) throw Error(name + ": shape: negative dimension in " + ShapeRepr(shape));
    if (s != 0 && n > std::numeric_limits<int64_t>::max() / 4 / s) {
      throw Error(name + ": shape: " + ShapeRepr(shape) + " is too large");
    }
    n *= s;
  }
  return n;
}

// the header as numpy 1.24 writes it: dict, growth padding, spaces and '\n' to a multiple
// of 64 bytes (counting magic, version and the length field)
std::string Header(NpyDtype dtype, const std::vector<int64_t>& shape) {
  std::string dict = "{'descr': '" + std::string(Descr(dtype)) +
                     "', 'fortran_order': False, 'shape': " + ShapeRepr(shape) + ", }";
  if (!shape.empty()) {
    const size_t digits = std::to_string(shape[0]).size();
    if (digits < kGrowthAxisMaxDigits) dict.append(kGrowthAxisMaxDigits - digits, ' ');
  }
  const size_t hlen = dict.size() + 1;
  const size_t pad = kAlign - ((kMagicLen + 2 + 2 + hlen) % kAlign);
  dict.append(pad, ' ');
  dict += '\n';
  FDB_CHECK_MSG(dict.size() <= 65535, "npy header too long for format 1.0");
  std::string out(kMagic, kMagicLen);
  out += '\x01';
  out += '\x00';
  out += static_cast<char>(dict.size() & 0xff);
  out += static_cast<char>((dict.size() >> 8) & 0xff);
  return out + dict;
}

// --- header parsing: a tiny parser for the python dict literal numpy writes ---

struct ParsedHeader {
  NpyDtype dtype = NpyDtype::kFloat32;
  std::vector<int64_t> shape;
  size_t data_offset = 0;  // bytes before the data
};

class DictParser {
 public:
  DictParser(std::string_view text, const std::string& name) : s_(text), name_(name) {}

  ParsedHeader Parse() {
    ParsedHeader h;
    bool have_descr = false, have_order = false, have_shape = false;
    Skip();
    Expect('{');
    while (true) {
      Skip();
      if (Peek() == '}') {
        ++pos_;
        break;
      }
      const std::string key = String();
      Skip();
      Expect(':');
      Skip();
      if (key == "descr") {
        const std::string descr = String();
        if (descr == "<f4") {
          h.dtype = NpyDtype::kFloat32;
        } else if (descr == "<i4") {
          h.dtype = NpyDtype::kInt32;
        } else if (descr == "|u1" || descr == "<u1" || descr == "u1") {
          h.dtype = NpyDtype::kUInt8;
        } else {
          throw Error(name_ + ": dtype: unsupported dtype '" + descr +
                      "' (only little-endian float32 '<f4', int32 '<i4' and uint8 '|u1')");
        }
        have_descr = true;
      } else if (key == "fortran_order") {
        if (s_.substr(pos_, 5) == "False") {
          pos_ += 5;
        } else if (s_.substr(pos_, 4) == "True") {
          throw Error(name_ + ": fortran_order: True is not supported (only C order)");
        } else {
          Fail("fortran_order must be True or False");
        }
        have_order = true;
      } else if (key == "shape") {
        h.shape = Tuple();
        have_shape = true;
      } else {
        Fail("unknown key '" + key + "'");
      }
      Skip();
      if (Peek() == ',') {
        ++pos_;
      } else if (Peek() != '}') {
        Fail("expected ',' or '}'");
      }
    }
    Skip();
    if (pos_ != s_.size()) Fail("trailing characters after the dict");
    if (!have_descr) Fail("missing key 'descr'");
    if (!have_order) Fail("missing key 'fortran_order'");
    if (!have_shape) Fail("missing key 'shape'");
    return h;
  }

 private:
  [[noreturn]] void Fail(const std::string& what) const {
    throw Error(name_ + ": malformed npy header: " + what + " at column " + std::to_string(pos_) +
                " in \"" + std::string(s_) + "\"");
  }
  char Peek() const { return pos_ < s_.size() ? s_[pos_] : '\0'; }
  void Skip() {
    while (pos_ < s_.size() && (s_[pos_] == ' ' || s_[pos_] == '\n' || s_[pos_] == '\t')) ++pos_;
  }
  void Expect(char c) {
    if (Peek() != c) Fail(std::string("expected '") + c + "'");
    ++pos_;
  }
  std::string String() {
    const char q = Peek();
    if (q != '\'' && q != '"') Fail("expected a quoted string");
    const size_t end = s_.find(q, pos_ + 1);
    if (end == std::string_view::npos) Fail("unterminated string");
    std::string out(s_.substr(pos_ + 1, end - pos_ - 1));
    pos_ = end + 1;
    return out;
  }
  std::vector<int64_t> Tuple() {
    std::vector<int64_t> out;
    Expect('(');
    while (true) {
      Skip();
      if (Peek() == ')') {
        ++pos_;
        return out;
      }
      if (Peek() < '0' || Peek() > '9') Fail("expected a non-negative integer in shape");
      int64_t v = 0;
      while (Peek() >= '0' && Peek() <= '9') {
        if (v > (std::numeric_limits<int64_t>::max() - 9) / 10) Fail("shape dimension too large");
        v = v * 10 + (Peek() - '0');
        ++pos_;
      }
      // python 2 era files may write "3L"
      if (Peek() == 'L') ++pos_;
      out.push_back(v);
      Skip();
      if (Peek() == ',') {
        ++pos_;
      } else if (Peek() != ')') {
        Fail("expected ',' or ')' in shape");
      }
    }
  }

  std::string_view s_;
  const std::string& name_;
  size_t pos_ = 0;
};

// reads the preamble (magic, version, header length) from the first bytes of the file;
// returns the total preamble size and the header length
struct Preamble {
  size_t prefix = 0;      // bytes before the header text
  size_t header_len = 0;  // bytes of header text
};

Preamble ParsePreamble(std::string_view head, const std::string& name) {
  if (head.size() < kMagicLen + 2 || std::memcmp(head.data(), kMagic, kMagicLen) != 0) {
    throw Error(name + ": bad magic: not a .npy file (expected \\x93NUMPY)");
  }
  const auto major = static_cast<unsigned char>(head[6]);
  const auto minor = static_cast<unsigned char>(head[7]);
  if ((major != 1 && major != 2 && major != 3) || minor != 0) {
    throw Error(name + ": version: unsupported npy format version " + std::to_string(major) + "." +
                std::to_string(minor) + " (supported: 1.0, 2.0, 3.0)");
  }
  Preamble p;
  const size_t len_bytes = major == 1 ? 2 : 4;
  p.prefix = kMagicLen + 2 + len_bytes;
  if (head.size() < p.prefix) throw Error(name + ": truncated: file ends inside the npy preamble");
  for (size_t i = 0; i < len_bytes; ++i) {
    p.header_len |= static_cast<size_t>(static_cast<unsigned char>(head[8 + i])) << (8 * i);
  }
  return p;
}

ParsedHeader ParseHeaderText(std::string_view text, size_t prefix, const std::string& name) {
  ParsedHeader h = DictParser(text, name).Parse();
  h.data_offset = prefix + text.size();
  return h;
}

void CheckDataSize(const ParsedHeader& h, uint64_t data_bytes, const std::string& name) {
  const uint64_t want =
      static_cast<uint64_t>(CheckedCount(h.shape, name)) * static_cast<uint64_t>(NpyItemSize(h.dtype));
  if (data_bytes < want) {
    throw Error(name + ": truncated: data has " + std::to_string(data_bytes) + " bytes but shape " +
                ShapeRepr(h.shape) + " needs " + std::to_string(want));
  }
  if (data_bytes > want) {
    throw Error(name + ": oversized: data has " + std::to_string(data_bytes) + " bytes but shape " +
                ShapeRepr(h.shape) + " needs only " + std::to_string(want));
  }
}

// sizes the right vector of `a` and returns its storage
void* Allocate(NpyArray& a, int64_t count) {
  if (a.dtype == NpyDtype::kFloat32) {
    a.f32.resize(static_cast<size_t>(count));
    return a.f32.data();
  }
  if (a.dtype == NpyDtype::kUInt8) {
    a.u8.resize(static_cast<size_t>(count));
    return a.u8.data();
  }
  a.i32.resize(static_cast<size_t>(count));
  return a.i32.data();
}

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

void WriteNpy(const std::string& path, NpyDtype dtype, const std::vector<int64_t>& shape,
              const void* data) {
  const int64_t count = CheckedCount(shape, path);
  File f(std::fopen(path.c_str(), "wb"));
  if (!f) throw Error(path + ": cannot open for writing: " + std::strerror(errno));
  const std::string header = Header(dtype, shape);
  // header then the data straight from the caller's buffer, no copy
  bool ok = std::fwrite(header.data(), 1, header.size(), f.get()) == header.size();
  const size_t bytes = static_cast<size_t>(count) * static_cast<size_t>(NpyItemSize(dtype));
  if (ok && bytes > 0) ok = std::fwrite(data, 1, bytes, f.get()) == bytes;
  if (!ok) throw Error(WriteFailure(path, header.size() + bytes, errno));
  if (std::fclose(f.release()) != 0) throw Error(WriteFailure(path, header.size() + bytes, errno));
}

}  // namespace

int NpyItemSize(NpyDtype dtype) { return dtype == NpyDtype::kUInt8 ? 1 : 4; }

std::string EncodeNpy(NpyDtype dtype, const std::vector<int64_t>& shape, const void* data) {
  const int64_t count = CheckedCount(shape, "EncodeNpy");
  std::string out = Header(dtype, shape);
  const size_t bytes = static_cast<size_t>(count) * static_cast<size_t>(NpyItemSize(dtype));
  if (bytes > 0) out.append(static_cast<const char*>(data), bytes);
  return out;
}

NpyArray DecodeNpy(const std::string& bytes, const std::string& name) {
  const Preamble p = ParsePreamble(bytes, name);
  if (bytes.size() < p.prefix + p.header_len) {
    throw Error(name + ": truncated: file ends inside the npy header");
  }
  const ParsedHeader h =
      ParseHeaderText(std::string_view(bytes).substr(p.prefix, p.header_len), p.prefix, name);
  CheckDataSize(h, bytes.size() - h.data_offset, name);
  NpyArray a;
  a.dtype = h.dtype;
  a.shape = h.shape;
  const int64_t count = CheckedCount(h.shape, name);
  void* dst = Allocate(a, count);
  if (count > 0) {
    std::memcpy(dst, bytes.data() + h.data_offset,
                static_cast<size_t>(count) * static_cast<size_t>(NpyItemSize(a.dtype)));
  }
  return a;
}

void WriteNpyF32(const std::string& path, const std::vector<int64_t>& shape, const float* data) {
  WriteNpy(path, NpyDtype::kFloat32, shape, data);
}

void WriteNpyI32(const std::string& path, const std::vector<int64_t>& shape, const int32_t* data) {
  WriteNpy(path, NpyDtype::kInt32, shape, data);
}

void WriteNpyU8(const std::string& path, const std::vector<int64_t>& shape, const uint8_t* data) {
  WriteNpy(path, NpyDtype::kUInt8, shape, data);
}

NpyArray ReadNpy(const std::string& path) {
  File f(std::fopen(path.c_str(), "rb"));
  if (!f) throw Error(path + ": cannot open: " + std::strerror(errno));
  if (std::fseek(f.get(), 0, SEEK_END) != 0) throw Error(path + ": cannot seek");
  const long file_size = std::ftell(f.get());
  if (file_size < 0) throw Error(path + ": cannot tell the file size");
  std::rewind(f.get());

  // preamble and header first, then one bulk read of the data into the vector
  char pre[12] = {};
  const size_t got = std::fread(pre, 1, sizeof(pre), f.get());
  const Preamble p = ParsePreamble(std::string_view(pre, got), path);
  if (static_cast<uint64_t>(file_size) < p.prefix + p.header_len) {
    throw Error(path + ": truncated: file ends inside the npy header");
  }
  std::string text(p.header_len, '\0');
  if (std::fseek(f.get(), static_cast<long>(p.prefix), SEEK_SET) != 0 ||
      std::fread(text.data(), 1, text.size(), f.get()) != text.size()) {
    throw Error(path + ": read failed in the npy header");
  }
  const ParsedHeader h = ParseHeaderText(text, p.prefix, path);
  CheckDataSize(h, static_cast<uint64_t>(file_size) - h.data_offset, path);

  NpyArray a;
  a.dtype = h.dtype;
  a.shape = h.shape;
  const int64_t count = CheckedCount(h.shape, path);
  void* dst = Allocate(a, count);
  const size_t bytes = static_cast<size_t>(count) * static_cast<size_t>(NpyItemSize(a.dtype));
  if (bytes > 0 && std::fread(dst, 1, bytes, f.get()) != bytes) {
    throw Error(path + ": truncated: read failed in the data");
  }
  return a;
}

namespace {

void PreadAll(int fd, uint64_t offset, char* dst, size_t bytes, const std::string& name,
              const char* where) {
  while (bytes > 0) {
    const ssize_t got = ::pread(fd, dst, bytes, static_cast<off_t>(offset));
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) throw Error(name + ": read failed in the " + where + ": " + std::strerror(errno));
    if (got == 0) throw Error(name + ": truncated: file ends inside the " + where);
    dst += got;
    offset += static_cast<uint64_t>(got);
    bytes -= static_cast<size_t>(got);
  }
}

}  // namespace

NpyHeader ReadNpyHeader(int fd, uint64_t file_size, const std::string& name) {
  char pre[12] = {};
  const size_t avail = static_cast<size_t>(std::min<uint64_t>(file_size, sizeof(pre)));
  PreadAll(fd, 0, pre, avail, name, "npy preamble");
  const Preamble p = ParsePreamble(std::string_view(pre, avail), name);
  if (file_size < p.prefix + p.header_len) {
    throw Error(name + ": truncated: file ends inside the npy header");
  }
  std::string text(p.header_len, '\0');
  PreadAll(fd, p.prefix, text.data(), p.header_len, name, "npy header");
  const ParsedHeader h = ParseHeaderText(text, p.prefix, name);
  if (h.dtype == NpyDtype::kUInt8) {
    throw Error(name + ": dtype: uint8 '|u1' is not supported here (only float32 '<f4' and int32 '<i4')");
  }
  CheckDataSize(h, file_size - h.data_offset, name);
  return {h.dtype, h.shape, h.data_offset};
}

}  // namespace fdb::core
