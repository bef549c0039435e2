#include "core/npy.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fcntl.h>
#include <unistd.h>

#include <cstring>
#include <numeric>

#include "core/error.h"
#include "tests/core/test_util.h"

namespace fdb::core {
namespace {

using testing::ErrorOf;
using ::testing::AllOf;
using ::testing::HasSubstr;
using testing::TempDir;

// magic, version 1.0, header length 118 (0x76): what numpy 1.24 writes for small shapes
const std::string kPrefix("\x93NUMPY\x01\x00\x76\x00", 10);

std::string Le32(uint32_t v) {
  std::string s(4, '\0');
  std::memcpy(s.data(), &v, 4);
  return s;
}

std::string F32Bytes(std::initializer_list<float> values) {
  std::string s;
  for (float f : values) {
    uint32_t u;
    std::memcpy(&u, &f, 4);
    s += Le32(u);
  }
  return s;
}

TEST(Npy, EncodesFloat32MatrixExactlyAsNumpy) {
  std::vector<float> data(12);
  std::iota(data.begin(), data.end(), 0.0f);
  const std::string expected =
      kPrefix + "{'descr': '<f4', 'fortran_order': False, 'shape': (3, 4), }" +
      std::string(58, ' ') + "\n" + F32Bytes({0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11});
  const std::string bytes = EncodeNpy(NpyDtype::kFloat32, {3, 4}, data.data());
  EXPECT_EQ(bytes, expected);
  EXPECT_EQ((bytes.size() - 48) % 64, 0u);  // data starts at 128

  const NpyArray a = DecodeNpy(bytes, "m.npy");
  EXPECT_EQ(a.dtype, NpyDtype::kFloat32);
  EXPECT_EQ(a.shape, (std::vector<int64_t>{3, 4}));
  EXPECT_EQ(a.f32, data);
  EXPECT_TRUE(a.i32.empty());
}

TEST(Npy, EncodesRankZeroExactly) {
  const float x = 1.5f;
  const std::string expected = kPrefix + "{'descr': '<f4', 'fortran_order': False, 'shape': (), }" +
                               std::string(62, ' ') + "\n" + std::string("\x00\x00\xc0\x3f", 4);
  const std::string bytes = EncodeNpy(NpyDtype::kFloat32, {}, &x);
  EXPECT_EQ(bytes, expected);
  const NpyArray a = DecodeNpy(bytes, "s.npy");
  EXPECT_TRUE(a.shape.empty());
  ASSERT_EQ(a.f32.size(), 1u);
  EXPECT_EQ(a.f32[0], 1.5f);
}

TEST(Npy, EncodesInt32VectorExactly) {
  const std::vector<int32_t> v = {0, 1, 2, 3, -4};
  const std::string expected =
      kPrefix + "{'descr': '<i4', 'fortran_order': False, 'shape': (5,), }" + std::string(60, ' ') +
      "\n" + Le32(0) + Le32(1) + Le32(2) + Le32(3) + Le32(static_cast<uint32_t>(-4));
  const std::string bytes = EncodeNpy(NpyDtype::kInt32, {5}, v.data());
  EXPECT_EQ(bytes, expected);
  const NpyArray a = DecodeNpy(bytes, "v.npy");
  EXPECT_EQ(a.dtype, NpyDtype::kInt32);
  EXPECT_EQ(a.shape, (std::vector<int64_t>{5}));
  EXPECT_EQ(a.i32, v);
  EXPECT_TRUE(a.f32.empty());
}

TEST(Npy, ZeroDimensionShapes) {
  const std::string expected = kPrefix +
                               "{'descr': '<f4', 'fortran_order': False, 'shape': (0, 3), }" +
                               std::string(58, ' ') + "\n";
  EXPECT_EQ(EncodeNpy(NpyDtype::kFloat32, {0, 3}, nullptr), expected);
  const NpyArray a = DecodeNpy(expected, "z.npy");
  EXPECT_EQ(a.shape, (std::vector<int64_t>{0, 3}));
  EXPECT_TRUE(a.f32.empty());

  const std::string b = EncodeNpy(NpyDtype::kInt32, {2, 3, 0, 1}, nullptr);
  EXPECT_EQ(b, kPrefix + "{'descr': '<i4', 'fortran_order': False, 'shape': (2, 3, 0, 1), }" +
                   std::string(52, ' ') + "\n");
  EXPECT_EQ(DecodeNpy(b, "z4.npy").shape, (std::vector<int64_t>{2, 3, 0, 1}));
}

TEST(Npy, HeaderIsAlwaysAMultipleOf64) {
  for (int64_t first : {1LL, 12LL, 123456789LL, 1000000000000LL}) {
    for (size_t rank = 1; rank <= 6; ++rank) {
      // first dimension large, a zero dimension last so no data is needed (rank 1: one value)
      std::vector<int64_t> shape(rank, 0);
      shape[0] = rank == 1 ? 1 : first;
      const float one = 1.0f;
      const std::string b = EncodeNpy(NpyDtype::kFloat32, shape, &one);
      const size_t header_len = static_cast<unsigned char>(b[8]) +
                                256 * static_cast<size_t>(static_cast<unsigned char>(b[9]));
      ASSERT_EQ((10 + header_len) % 64, 0u) << "rank " << rank;
      EXPECT_EQ(b[10 + header_len - 1], '\n');
      EXPECT_EQ(DecodeNpy(b, "x.npy").shape, shape);
    }
  }
}

TEST(Npy, ParsesOtherKeyOrdersAndOldPadding) {
  // numpy < 1.23 pads minimally; other writers order keys differently or use double quotes
  std::string dict = "{\"shape\": (2,), \"fortran_order\": False, \"descr\": \"<f4\"}";
  std::string header = dict + std::string(64 - (10 + dict.size() + 1) % 64, ' ') + "\n";
  std::string bytes = std::string("\x93NUMPY\x01\x00", 8);
  bytes += static_cast<char>(header.size());
  bytes += '\0';
  bytes += header + F32Bytes({3.5f, -1.0f});
  const NpyArray a = DecodeNpy(bytes, "o.npy");
  EXPECT_EQ(a.f32, (std::vector<float>{3.5f, -1.0f}));
}

TEST(Npy, Version2HeaderIsAccepted) {
  std::string header = "{'descr': '<i4', 'fortran_order': False, 'shape': (1,), }";
  header += std::string(64 - (12 + header.size() + 1) % 64, ' ') + "\n";
  std::string bytes = std::string("\x93NUMPY\x02\x00", 8) + Le32(header.size()) + header + Le32(7);
  EXPECT_EQ(DecodeNpy(bytes, "v2.npy").i32, (std::vector<int32_t>{7}));
}

// --- every malformed input is an fdb::Error naming the file and what is wrong ---

std::string Good() {
  const float x[2] = {1, 2};
  return EncodeNpy(NpyDtype::kFloat32, {2}, x);
}

std::string WithDict(const std::string& dict) {
  std::string header = dict + std::string(118 - dict.size() - 1, ' ') + "\n";
  return kPrefix + header;
}

TEST(NpyErrors, BadMagic) {
  std::string b = Good();
  b[1] = 'X';
  const std::string msg = ErrorOf([&] { DecodeNpy(b, "bad.npy"); });
  EXPECT_THAT(msg, HasSubstr("bad.npy"));
  EXPECT_THAT(msg, HasSubstr("magic"));
  EXPECT_THAT(ErrorOf([&] { DecodeNpy("", "empty.npy"); }), HasSubstr("magic"));
}

TEST(NpyErrors, UnsupportedVersion) {
  std::string b = Good();
  b[6] = 9;
  const std::string msg = ErrorOf([&] { DecodeNpy(b, "v9.npy"); });
  EXPECT_THAT(msg, HasSubstr("v9.npy"));
  EXPECT_THAT(msg, HasSubstr("version 9.0"));
}

TEST(NpyErrors, MalformedHeader) {
  for (const std::string dict :
       {"{'descr': '<f4', 'fortran_order': False}",                     // no shape
        "{'descr': '<f4', 'fortran_order': False, 'shape': (2, x), }",  // bad number
        "{'descr': '<f4', 'fortran_order': Maybe, 'shape': (2,), }",
        "{'descr': '<f4', 'fortran_order': False, 'shape': (2,), 'extra': 1}", "['descr', '<f4']",
        "{'descr: '<f4'"}) {
    const std::string msg = ErrorOf([&] { DecodeNpy(WithDict(dict) + F32Bytes({1, 2}), "h.npy"); });
    EXPECT_THAT(msg, HasSubstr("h.npy")) << dict;
    EXPECT_THAT(msg, HasSubstr("malformed npy header")) << dict;
  }
  // a header length that runs past the end of the file
  std::string b = Good().substr(0, 40);
  EXPECT_THAT(ErrorOf([&] { DecodeNpy(b, "short.npy"); }), HasSubstr("truncated"));
}

TEST(NpyErrors, UnsupportedDtype) {
  for (const char* descr : {"<f8", ">f4", "<i8", "<u2", "|b1"}) {
    const std::string dict =
        std::string("{'descr': '") + descr + "', 'fortran_order': False, 'shape': (2,), }";
    const std::string msg = ErrorOf([&] { DecodeNpy(WithDict(dict) + F32Bytes({1, 2}), "d.npy"); });
    EXPECT_THAT(msg, HasSubstr("d.npy"));
    EXPECT_THAT(msg, HasSubstr("unsupported dtype '" + std::string(descr) + "'"));
  }
}

// camera images: uint8 '|u1' as numpy writes it, one byte per value
TEST(Npy, EncodesUint8ImagesExactlyAndMemoryMappedReadersRefuseThem) {
  const std::vector<uint8_t> v = {0, 1, 127, 128, 255, 7};
  const std::string bytes = EncodeNpy(NpyDtype::kUInt8, {1, 2, 3}, v.data());
  const std::string dict = "{'descr': '|u1', 'fortran_order': False, 'shape': (1, 2, 3), }";
  EXPECT_EQ(bytes.substr(10, dict.size()), dict);
  EXPECT_EQ(bytes.size() % 64, v.size());
  EXPECT_EQ(bytes.substr(bytes.size() - v.size()), std::string(v.begin(), v.end()));
  const NpyArray a = DecodeNpy(bytes, "u.npy");
  EXPECT_EQ(a.dtype, NpyDtype::kUInt8);
  EXPECT_EQ(a.shape, (std::vector<int64_t>{1, 2, 3}));
  EXPECT_EQ(a.u8, v);
  EXPECT_TRUE(a.f32.empty());
  TempDir tmp;
  WriteNpyU8(tmp / "u.npy", {1, 2, 3}, v.data());
  EXPECT_EQ(ReadNpy(tmp / "u.npy").u8, v);
  EXPECT_THAT(ErrorOf([&] { DecodeNpy(bytes.substr(0, bytes.size() - 1), "t.npy"); }),
              HasSubstr("truncated"));
  const int fd = ::open((tmp / "u.npy").c_str(), O_RDONLY);
  ASSERT_GE(fd, 0);
  EXPECT_THAT(ErrorOf([&] { ReadNpyHeader(fd, bytes.size(), "u.npy"); }),
              AllOf(HasSubstr("u.npy"), HasSubstr("uint8")));
  ::close(fd);
}

TEST(NpyErrors, FortranOrder) {
  const std::string b =
      WithDict("{'descr': '<f4', 'fortran_order': True, 'shape': (2,), }") + F32Bytes({1, 2});
  const std::string msg = ErrorOf([&] { DecodeNpy(b, "f.npy"); });
  EXPECT_THAT(msg, HasSubstr("f.npy"));
  EXPECT_THAT(msg, HasSubstr("fortran_order"));
}

TEST(NpyErrors, TruncatedAndOversizedData) {
  const std::string b = Good();
  std::string msg = ErrorOf([&] { DecodeNpy(b.substr(0, b.size() - 1), "t.npy"); });
  EXPECT_THAT(msg, HasSubstr("t.npy"));
  EXPECT_THAT(msg, HasSubstr("truncated"));
  msg = ErrorOf([&] { DecodeNpy(b + "xxxx", "o.npy"); });
  EXPECT_THAT(msg, HasSubstr("o.npy"));
  EXPECT_THAT(msg, HasSubstr("oversized"));
}

TEST(NpyFile, WriteReadRoundTripAndErrorsNameThePath) {
  TempDir tmp;
  const std::vector<float> f = {1.f, -2.f, 3.25f, 1e-30f, 7.f, 8.f};
  WriteNpyF32(tmp / "a.npy", {2, 3}, f.data());
  EXPECT_EQ(testing::ReadBytes(tmp / "a.npy"), EncodeNpy(NpyDtype::kFloat32, {2, 3}, f.data()));
  NpyArray a = ReadNpy(tmp / "a.npy");
  EXPECT_EQ(a.shape, (std::vector<int64_t>{2, 3}));
  EXPECT_EQ(a.f32, f);

  const std::vector<int32_t> i = {5, 6, 7};
  WriteNpyI32(tmp / "i.npy", {3}, i.data());
  EXPECT_EQ(ReadNpy(tmp / "i.npy").i32, i);

  EXPECT_THAT(ErrorOf([&] { ReadNpy(tmp / "missing.npy"); }), HasSubstr(tmp / "missing.npy"));
  const std::string bytes = testing::ReadBytes(tmp / "a.npy");
  testing::WriteBytes(tmp / "t.npy", bytes.substr(0, bytes.size() - 3));
  const std::string msg = ErrorOf([&] { ReadNpy(tmp / "t.npy"); });
  EXPECT_THAT(msg, HasSubstr(tmp / "t.npy"));
  EXPECT_THAT(msg, HasSubstr("truncated"));
  testing::WriteBytes(tmp / "o.npy", bytes + "z");
  EXPECT_THAT(ErrorOf([&] { ReadNpy(tmp / "o.npy"); }), HasSubstr("oversized"));
  testing::WriteBytes(tmp / "h.npy", bytes.substr(0, 50));
  EXPECT_THAT(ErrorOf([&] { ReadNpy(tmp / "h.npy"); }), HasSubstr("truncated"));
  testing::WriteBytes(tmp / "e.npy", "");
  EXPECT_THAT(ErrorOf([&] { ReadNpy(tmp / "e.npy"); }), HasSubstr("magic"));
}

TEST(NpyNumpy, NumpyLoadsOurFilesAndWeLoadNumpys) {
  const std::string py = testing::PythonWithNumpy();
  if (py.empty()) GTEST_SKIP() << "python3 with numpy not found; numpy interop not tested";
  TempDir tmp;
  std::vector<float> f(2 * 3 * 4);
  for (size_t k = 0; k < f.size(); ++k) f[k] = 0.5f * static_cast<float>(k) - 3.0f;
  WriteNpyF32(tmp / "ours.npy", {2, 3, 4}, f.data());
  const std::vector<int32_t> i = {-1, 0, 2147483647};
  WriteNpyI32(tmp / "ours_i.npy", {3}, i.data());
  const float s = 2.5f;
  WriteNpyF32(tmp / "ours_s.npy", {}, &s);
  WriteNpyF32(tmp / "ours_z.npy", {0, 5}, nullptr);
  const std::vector<uint8_t> u = {0, 9, 255, 128};
  WriteNpyU8(tmp / "ours_u.npy", {2, 2}, u.data());

  // numpy checks our files, writes its own, and saves what np.save writes for byte comparison
  const std::string script = tmp / "check.py";
  {
    std::ofstream out(script);
    out << "import numpy as np, sys\n"
           "d = sys.argv[1]\n"
           "a = np.load(d + '/ours.npy')\n"
           "assert a.dtype == np.float32 and a.shape == (2, 3, 4), (a.dtype, a.shape)\n"
           "assert np.array_equal(a.ravel(), 0.5 * np.arange(24, dtype=np.float32) - 3)\n"
           "b = np.load(d + '/ours_i.npy')\n"
           "assert b.dtype == np.int32 and list(b) == [-1, 0, 2147483647]\n"
           "s = np.load(d + '/ours_s.npy')\n"
           "assert s.shape == () and s == 2.5\n"
           "z = np.load(d + '/ours_z.npy')\n"
           "assert z.shape == (0, 5) and z.dtype == np.float32\n"
           "u = np.load(d + '/ours_u.npy')\n"
           "assert u.dtype == np.uint8 and u.ravel().tolist() == [0, 9, 255, 128]\n"
           "np.save(d + '/theirs_u.npy', np.array([[3, 250], [0, 1]], dtype=np.uint8))\n"
           "np.save(d + '/theirs.npy', np.arange(6, dtype=np.float32).reshape(3, 2) / 4)\n"
           "np.save(d + '/theirs_i.npy', np.array([[1, -2], [3, 4]], dtype=np.int32))\n"
           "np.save(d + '/same.npy', (0.5 * np.arange(24, dtype=np.float32) - 3).reshape(2, 3, "
           "4))\n";
  }
  const std::string cmd = py + " " + script + " " + tmp.path();
  ASSERT_EQ(std::system(cmd.c_str()), 0) << "numpy rejected our files: " << cmd;

  const NpyArray t = ReadNpy(tmp / "theirs.npy");
  EXPECT_EQ(t.shape, (std::vector<int64_t>{3, 2}));
  EXPECT_EQ(t.f32, (std::vector<float>{0, 0.25f, 0.5f, 0.75f, 1.0f, 1.25f}));
  const NpyArray ti = ReadNpy(tmp / "theirs_i.npy");
  EXPECT_EQ(ti.dtype, NpyDtype::kInt32);
  EXPECT_EQ(ti.i32, (std::vector<int32_t>{1, -2, 3, 4}));
  const NpyArray tu = ReadNpy(tmp / "theirs_u.npy");
  EXPECT_EQ(tu.dtype, NpyDtype::kUInt8);
  EXPECT_EQ(tu.u8, (std::vector<uint8_t>{3, 250, 0, 1}));
  // the installed numpy writes exactly our bytes
  EXPECT_EQ(testing::ReadBytes(tmp / "same.npy"), testing::ReadBytes(tmp / "ours.npy"));
}

}  // namespace
}  // namespace fdb::core
