// Float32 matrix products for the GEMMs of nn's recurrences (the LSTM's and GRU's input
// projections, their weight gradients and the per-step recurrent products): C = op(A) op(B) or
// C += op(A) op(B), column-major. Dense layers (heads, MLPs, baselines) stay on Eigen's product.
//
// Why not Eigen's product here: on this project's machines (AVX-512 with two 512-bit FMA pipes,
// about 220 GFLOP/s per core) Eigen 3.4's float GEBP kernel reaches 118-137 GFLOP/s on one core
// on the LSTM's shapes, 55-60 % of the FMA peak, and these products are 90 % of a training
// step's arithmetic at input 4096. This one is the usual packed, blocked scheme (BLIS's loop
// order): op(B) is packed in kc x 12 slivers, op(A) in 32 x kc slivers, and a 32 x 12
// register-blocked micro-kernel (24 accumulators) runs over them. On AVX2 + FMA CPUs without
// AVX-512 (16 ymm registers) an AVX2 kernel runs the same 32 x 12 tile as four 16 x 6 sub-tiles,
// 128 depths at a time; elsewhere a portable kernel uses std::fma. The three compute the same
// sums in the same order, so they give the same bits (docs/gemm.md has the kernels and figures).
//
// Determinism: every element of C is summed over k in the same order (depth blocks of kKc, each
// summed sequentially with FMAs, added to C in block order) whatever the number of threads;
// threads only split the output blocks. So results are bitwise independent of nn::Threads().
#pragma once

#include <cstdint>

#include "nn/params.h"

namespace fdb::nn {

enum class Trans { kNo, kYes };

// C (m x n, leading dimension ldc) = op(A) op(B), or += when `accumulate`. op(A) is m x k: A is
// stored m x k (kNo, lda >= m) or k x m (kYes, lda >= k); op(B) is k x n likewise. C must not
// overlap A or B. Work is split over nn::Threads() (OpenMP) when the product is large enough.
void Gemm(Trans ta, Trans tb, int64_t m, int64_t n, int64_t k, const float* a, int64_t lda,
          const float* b, int64_t ldb, float* c, int64_t ldc, bool accumulate);

using ConstMatRef = Eigen::Ref<const Mat, 0, Eigen::OuterStride<>>;
using MatRef = Eigen::Ref<Mat, 0, Eigen::OuterStride<>>;

// The Eigen-facing forms below send products with fewer than 128 output columns (the per-step
// recurrent product of a narrow batch) to Eigen's product instead, where repacking the weight at
// every step would cost more than the kernel gains; both paths are thread-count independent.

// c = op(a) op(b); c is resized (so it must not be a or b).
void MatMul(const ConstMatRef& a, Trans ta, const ConstMatRef& b, Trans tb, Mat& c);
// c = op(a) op(b) into a view (a block or a map) that already has the product's shape.
void MatMulInto(const ConstMatRef& a, Trans ta, const ConstMatRef& b, Trans tb, MatRef c);
// c += op(a) op(b); c must already have the product's shape.
void MatMulAdd(const ConstMatRef& a, Trans ta, const ConstMatRef& b, Trans tb, MatRef c);

}  // namespace fdb::nn
