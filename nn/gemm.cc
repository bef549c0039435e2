#include "nn/gemm.h"

#include <algorithm>
#include <cstring>

#include <cmath>

#if defined(__AVX512F__) || (defined(__AVX2__) && defined(__FMA__))
#include <immintrin.h>
#endif

#include "core/error.h"
#include "nn/threads.h"

namespace fdb::nn {
namespace {

// Register block (kMr rows x kNr columns of C), and the cache blocks: a kc x kNr sliver of op(B)
// (24 KB) stays in L1 while the kernel walks a kMc x kc block of op(A) (512 KB, L2); op(B)'s
// kc x kNc panel (6 MB) is shared by the threads from L3.
constexpr int64_t kMr = 32, kNr = 12;
constexpr int64_t kKc = 512, kMc = 256, kNc = 3072;
constexpr int64_t kItemSlivers = 32;  // op(B) slivers per work item (384 columns)
static_assert(kMc % kMr == 0 && kNc % kNr == 0 && kNc % (kItemSlivers * kNr) == 0);

// acc = sum over p of a[:, p] b[p, :] for one kMr x kNr tile; then c = acc or c += acc.
#if defined(__AVX512F__)
void Kernel(int64_t kc, const float* __restrict a, const float* __restrict b, float* c, int64_t ldc,
            bool overwrite) {
  __m512 c0[kNr], c1[kNr];
#pragma GCC unroll 12
  for (int j = 0; j < kNr; ++j) c0[j] = c1[j] = _mm512_setzero_ps();
  for (int64_t p = 0; p < kc; ++p) {
    const __m512 a0 = _mm512_loadu_ps(a), a1 = _mm512_loadu_ps(a + 16);
#pragma GCC unroll 12
    for (int j = 0; j < kNr; ++j) {
      const __m512 bj = _mm512_set1_ps(b[j]);
      c0[j] = _mm512_fmadd_ps(a0, bj, c0[j]);
      c1[j] = _mm512_fmadd_ps(a1, bj, c1[j]);
    }
    a += kMr;
    b += kNr;
  }
#pragma GCC unroll 12
  for (int j = 0; j < kNr; ++j) {
    float* cj = c + j * ldc;
    if (!overwrite) {
      c0[j] = _mm512_add_ps(_mm512_loadu_ps(cj), c0[j]);
      c1[j] = _mm512_add_ps(_mm512_loadu_ps(cj + 16), c1[j]);
    }
    _mm512_storeu_ps(cj, c0[j]);
    _mm512_storeu_ps(cj + 16, c1[j]);
  }
}
#elif defined(__AVX2__) && defined(__FMA__)
// AVX2 + FMA (16 ymm registers): the same 32 x 12 tile, as four 16 x 6 sub-tiles (12
// accumulators, two loads of op(A) and six broadcasts of op(B) per depth step), taken over
// kAvx2Chunk depths at a time, so that the chunk of both slivers (A 16 KB, B 6 KB) is read from L1
// by all four; between chunks the accumulators rest in a scratch tile (exact: a store and a load).
// Each element's sum is still one FMA per p, sequential over p from zero, then added to C: the
// AVX-512 kernel's sums, bit for bit.
// 128 measured against 64 and 512 (whole depth block, no chunks) on this project's AVX2 machine
// (AMD EPYC, Zen 3): 512 loses 5-25 % on the conv shapes (docs/gemm.md); 64 and 128 are close.
constexpr int64_t kAvx2Chunk = 128;

// acc (16 x 6) = `from` (ld kMr; zero when null) + a b over kc depths; then stored to `to` (ld),
// added to what is there when `add`.
inline void SubTile(int64_t kc, const float* __restrict a, const float* __restrict b, const float* from,
                    float* to, int64_t ld, bool add) {
  __m256 c0[6], c1[6];
#pragma GCC unroll 6
  for (int j = 0; j < 6; ++j) {
    c0[j] = from ? _mm256_loadu_ps(from + j * kMr) : _mm256_setzero_ps();
    c1[j] = from ? _mm256_loadu_ps(from + j * kMr + 8) : _mm256_setzero_ps();
  }
  for (int64_t p = 0; p < kc; ++p) {
    const __m256 a0 = _mm256_loadu_ps(a), a1 = _mm256_loadu_ps(a + 8);
#pragma GCC unroll 6
    for (int j = 0; j < 6; ++j) {
      const __m256 bj = _mm256_broadcast_ss(b + j);
      c0[j] = _mm256_fmadd_ps(a0, bj, c0[j]);
      c1[j] = _mm256_fmadd_ps(a1, bj, c1[j]);
    }
    a += kMr;
    b += kNr;
  }
#pragma GCC unroll 6
  for (int j = 0; j < 6; ++j) {
    float* tj = to + j * ld;
    if (add) {
      c0[j] = _mm256_add_ps(_mm256_loadu_ps(tj), c0[j]);
      c1[j] = _mm256_add_ps(_mm256_loadu_ps(tj + 8), c1[j]);
    }
    _mm256_storeu_ps(tj, c0[j]);
    _mm256_storeu_ps(tj + 8, c1[j]);
  }
}

void Kernel(int64_t kc, const float* __restrict a, const float* __restrict b, float* c, int64_t ldc,
            bool overwrite) {
  alignas(32) float acc[kNr * kMr];
  for (int64_t p0 = 0; p0 < kc; p0 += kAvx2Chunk) {
    const int64_t pc = std::min(kAvx2Chunk, kc - p0);
    const bool first = p0 == 0, last = p0 + pc == kc;
    for (int64_t jb = 0; jb < kNr; jb += 6) {
      for (int64_t ib = 0; ib < kMr; ib += 16) {
        float* t = acc + ib + jb * kMr;
        if (last) {
          SubTile(pc, a + p0 * kMr + ib, b + p0 * kNr + jb, first ? nullptr : t, c + ib + jb * ldc, ldc, !overwrite);
        } else {
          SubTile(pc, a + p0 * kMr + ib, b + p0 * kNr + jb, first ? nullptr : t, t, kMr, false);
        }
      }
    }
  }
}
#else
// Portable form of the same sums (same order: sequential over p, one fused multiply-add each),
// so that it gives the vector kernels' bits. std::fma, not `acc += a * b`: whether that is
// contracted into an FMA is up to the compiler's -ffp-contract and the target (without an FMA
// instruction the product and the sum would be rounded separately).
void Kernel(int64_t kc, const float* __restrict a, const float* __restrict b, float* c, int64_t ldc,
            bool overwrite) {
  float acc[kNr][kMr] = {};
  for (int64_t p = 0; p < kc; ++p) {
    for (int j = 0; j < kNr; ++j) {
      const float bj = b[j];
      for (int i = 0; i < kMr; ++i) acc[j][i] = std::fma(a[i], bj, acc[j][i]);
    }
    a += kMr;
    b += kNr;
  }
  for (int j = 0; j < kNr; ++j)
    for (int i = 0; i < kMr; ++i) c[i + j * ldc] = overwrite ? acc[j][i] : c[i + j * ldc] + acc[j][i];
}
#endif

// Packs W lines (rows of op(A) or columns of op(B)) from line l0, depths p0 .. p0 + kc, as kc
// groups of W floats, zeros past `lines`. Element (line, p) is at src[line + p * ld] when the
// lines are contiguous (op(A) = A, op(B) = B^T) and at src[p + line * ld] otherwise.
template <int64_t W>
void PackSliver(bool lines_contiguous, const float* src, int64_t ld, int64_t lines, int64_t l0, int64_t p0,
                int64_t kc, float* dst) {
  const int64_t n = std::min(W, lines - l0);
  if (lines_contiguous) {
    for (int64_t p = 0; p < kc; ++p, dst += W) {
      std::memcpy(dst, src + l0 + (p0 + p) * ld, size_t(n) * sizeof(float));
      std::fill(dst + n, dst + W, 0.f);
    }
    return;
  }
  for (int64_t l = 0; l < W; ++l) {
    if (l >= n) {
      for (int64_t p = 0; p < kc; ++p) dst[p * W + l] = 0.f;
      continue;
    }
    const float* line = src + p0 + (l0 + l) * ld;
    for (int64_t p = 0; p < kc; ++p) dst[p * W + l] = line[p];
  }
}

// Packing buffers of the calling thread, grown once (no allocation or page faults per call).
FloatVector& Buffer(int which, size_t size) {
  thread_local FloatVector buffers[2];
  FloatVector& v = buffers[which];
  if (v.size() < size) v.resize(size);
  return v;
}

}  // namespace

void Gemm(Trans ta, Trans tb, int64_t m, int64_t n, int64_t k, const float* a, int64_t lda,
          const float* b, int64_t ldb, float* c, int64_t ldc, bool accumulate) {
  FDB_CHECK(m >= 0 && n >= 0 && k >= 0 && ldc >= std::max<int64_t>(m, 1));
  FDB_CHECK(lda >= std::max<int64_t>(ta == Trans::kNo ? m : k, 1));
  FDB_CHECK(ldb >= std::max<int64_t>(tb == Trans::kNo ? k : n, 1));
  if (m == 0 || n == 0) return;
  if (k == 0) {
    if (!accumulate)
      for (int64_t j = 0; j < n; ++j) std::fill(c + j * ldc, c + j * ldc + m, 0.f);
    return;
  }
  const int64_t m_slivers = (m + kMr - 1) / kMr;
  const int64_t m_blocks = (m + kMc - 1) / kMc;
  float* pa = Buffer(0, size_t(m_slivers * kMr * kKc)).data();
  float* pb = Buffer(1, size_t(std::min(kNc, (n + kNr - 1) / kNr * kNr) * kKc)).data();
  const int threads = Threads();
  for (int64_t jc = 0; jc < n; jc += kNc) {
    const int64_t nc = std::min(kNc, n - jc);
    const int64_t n_slivers = (nc + kNr - 1) / kNr;
    const int64_t n_items = (n_slivers + kItemSlivers - 1) / kItemSlivers;
    for (int64_t pc = 0; pc < k; pc += kKc) {
      const int64_t kc = std::min(kKc, k - pc);
      const bool overwrite = pc == 0 && !accumulate;
      const bool parallel = threads > 1 && double(m) * double(nc) * double(kc) > 4e6;
#pragma omp parallel num_threads(threads) if (parallel)
      {
#pragma omp for schedule(static)
        for (int64_t s = 0; s < n_slivers; ++s)
          PackSliver<kNr>(tb == Trans::kYes, b, ldb, n, jc + s * kNr, pc, kc, pb + s * kNr * kc);
#pragma omp for schedule(static)
        for (int64_t s = 0; s < m_slivers; ++s)
          PackSliver<kMr>(ta == Trans::kNo, a, lda, m, s * kMr, pc, kc, pa + s * kMr * kc);
        // implicit barrier: both panels are packed
#pragma omp for schedule(static)
        for (int64_t item = 0; item < m_blocks * n_items; ++item) {
          const int64_t mb = item / n_items, nb = item % n_items;
          const int64_t s_end = std::min(n_slivers, (nb + 1) * kItemSlivers);
          const int64_t r_end = std::min(m_slivers, (mb + 1) * (kMc / kMr));
          alignas(64) float edge[kMr * kNr];
          for (int64_t s = nb * kItemSlivers; s < s_end; ++s) {
            const int64_t col = jc + s * kNr, nr = std::min(kNr, n - col);
            for (int64_t r = mb * (kMc / kMr); r < r_end; ++r) {
              const int64_t row = r * kMr, mr = std::min(kMr, m - row);
              const float* as = pa + r * kMr * kc;
              const float* bs = pb + s * kNr * kc;
              float* ct = c + row + col * ldc;
              if (mr == kMr && nr == kNr) {
                Kernel(kc, as, bs, ct, ldc, overwrite);
              } else {  // a partial tile: through a full-size scratch tile
                Kernel(kc, as, bs, edge, kMr, true);
                for (int64_t j = 0; j < nr; ++j)
                  for (int64_t i = 0; i < mr; ++i)
                    ct[i + j * ldc] = overwrite ? edge[i + j * kMr] : ct[i + j * ldc] + edge[i + j * kMr];
              }
            }
          }
        }
      }
    }
  }
}

namespace {
// Products with fewer output columns than this go through Eigen's product: for the per-step
// recurrent product of a narrow batch (64 sequences: [1024 x 256] [256 x 64]) repacking the
// weight at every step costs more than the kernel gains (measured on two threads: LSTM step at
// input 256, 110 ms through nn::Gemm, 96 ms through Eigen). Eigen's blocking is fixed too
// (FDB_GEMM_KC), so both paths give the same bits on any number of threads.
constexpr int64_t kMinColumns = 128;

template <typename A, typename B>
void EigenProduct(const A& a, const B& b, MatRef& c, bool accumulate) {
  if (accumulate) {
    c.noalias() += a * b;
  } else {
    c.noalias() = a * b;
  }
}

void IntoView(const ConstMatRef& a, Trans ta, const ConstMatRef& b, Trans tb, MatRef& c, bool accumulate) {
  const int64_t m = ta == Trans::kNo ? a.rows() : a.cols(), k = ta == Trans::kNo ? a.cols() : a.rows();
  const int64_t kb = tb == Trans::kNo ? b.rows() : b.cols(), n = tb == Trans::kNo ? b.cols() : b.rows();
  FDB_CHECK(k == kb && c.rows() == m && c.cols() == n);
  if (n < kMinColumns) {
    if (ta == Trans::kNo && tb == Trans::kNo) EigenProduct(a, b, c, accumulate);
    if (ta == Trans::kNo && tb == Trans::kYes) EigenProduct(a, b.transpose(), c, accumulate);
    if (ta == Trans::kYes && tb == Trans::kNo) EigenProduct(a.transpose(), b, c, accumulate);
    if (ta == Trans::kYes && tb == Trans::kYes) EigenProduct(a.transpose(), b.transpose(), c, accumulate);
    return;
  }
  Gemm(ta, tb, m, n, k, a.data(), std::max<int64_t>(a.outerStride(), 1), b.data(),
       std::max<int64_t>(b.outerStride(), 1), c.data(), std::max<int64_t>(c.outerStride(), 1), accumulate);
}
}  // namespace

void MatMulInto(const ConstMatRef& a, Trans ta, const ConstMatRef& b, Trans tb, MatRef c) {
  IntoView(a, ta, b, tb, c, false);
}

void MatMulAdd(const ConstMatRef& a, Trans ta, const ConstMatRef& b, Trans tb, MatRef c) {
  IntoView(a, ta, b, tb, c, true);
}

void MatMul(const ConstMatRef& a, Trans ta, const ConstMatRef& b, Trans tb, Mat& c) {
  c.resize(ta == Trans::kNo ? a.rows() : a.cols(), tb == Trans::kNo ? b.cols() : b.rows());
  MatRef view(c);
  IntoView(a, ta, b, tb, view, false);
}

}  // namespace fdb::nn
