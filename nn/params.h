// Flat parameter storage (STYLE.md 6): every weight of a network lives in one float vector and
// each layer reads its matrices through Eigen::Map views at recorded offsets. Gradients use the
// same layout in a caller-owned buffer, so an optimizer sees one vector.
#pragma once

#include <Eigen/Core>
#include <Eigen/StdVector>
#include <cstdint>
#include <string>
#include <vector>

namespace fdb::nn {

// Column-major float matrices: a batch is a set of columns (batch-as-columns).
using Mat = Eigen::MatrixXf;
using Vec = Eigen::VectorXf;
using MapMat = Eigen::Map<Mat>;
using CMapMat = Eigen::Map<const Mat>;
using MapVec = Eigen::Map<Vec>;
using CMapVec = Eigen::Map<const Vec>;
// 64-byte aligned storage for flat parameter vectors: Eigen kernels then see the same
// alignment on every run, which keeps results bitwise reproducible.
using FloatVector = std::vector<float, Eigen::aligned_allocator<float>>;

// One named block of the flat vector: a rows x cols column-major matrix at `offset`.
struct Slot {
  std::string name;
  int64_t offset = 0;
  int rows = 0, cols = 0;
  int64_t size() const { return int64_t(rows) * cols; }
};

// Records the blocks of a network in registration order; each block starts on a multiple of
// 16 floats (64 bytes), the gaps hold zeros.
class ParamLayout {
 public:
  Slot Add(const std::string& name, int rows, int cols);
  int64_t size() const { return size_; }
  const std::vector<Slot>& slots() const { return slots_; }

 private:
  std::vector<Slot> slots_;
  int64_t size_ = 0;
};

inline CMapMat View(const float* base, const Slot& s) { return CMapMat(base + s.offset, s.rows, s.cols); }
inline MapMat View(float* base, const Slot& s) { return MapMat(base + s.offset, s.rows, s.cols); }
inline CMapVec ViewVec(const float* base, const Slot& s) { return CMapVec(base + s.offset, s.size()); }
inline MapVec ViewVec(float* base, const Slot& s) { return MapVec(base + s.offset, s.size()); }

}  // namespace fdb::nn
