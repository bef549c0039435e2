// Conv2d as im2col + nn::Gemm, one image at a time, and the pooling layers (nn/conv.h).
//
// Layout. Image b's im2col is a [P, C*k*k] column-major block (P = Ho*Wo output positions, the
// column (ci*k + ky)*k + kx holds that kernel tap for every position: Caffe's layout), stored as
// column b of cache.cols ([P*C*k*k, B]). With it every product of a layer reads and writes the
// batch-as-columns CHW layout directly, with no transposes of activations:
//   forward  y_b  [P, Cout] = cols_b [P, Ckk] W^T        (y_b is column b of y: CHW order)
//   dW           [Cout, Ckk] += dy_b^T cols_b           (summed over b in order)
//   dx       dcols_b [P, Ckk] = dy_b W, then col2im
// nn::Gemm packs an operand by plain copies when it is contiguous along the output dimension
// (cols_b and dy_b along P, W^T along Cout; for dx the weight is transposed once per call), so
// only dW, whose depth P is the contiguous dimension of both operands, packs by transposing.
//
// Threads: the forward and the input gradient run one image per loop iteration (each output
// element is computed by one iteration, whatever thread runs it), dW and db sum the images in
// index order, and nn::Gemm's bits do not depend on the thread count: results are bitwise the
// same on any nn::Threads().
#include "nn/conv.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "core/error.h"
#include "nn/gemm.h"
#include "nn/init.h"
#include "nn/threads.h"

namespace fdb::nn {
namespace {

// Whether a loop over `images` of `macs` each is worth a parallel region (whose start costs
// tens of microseconds, far more on a loaded machine). Either way every image is computed by the
// same code, so this only changes the speed.
bool Parallel(int64_t images, int64_t macs) { return images > 1 && double(images) * double(macs) > 4e6; }

// The forward and the backward pass share Cache::scratch with different sizes: it only grows,
// so that alternating passes do not free and fault in tens of megabytes each time.
void GrowScratch(Mat& scratch, int64_t size) {
  if (scratch.size() < size) scratch.resize(size, 1);
}

// An image's "phase planes": the zero-padded image [c, hp, wp] split, per channel, into s*s
// planes [hq, wq], plane (py, px) holding the padded positions (y s + py, x s + px). Kernel tap
// (ky, kx) of output (oy, ox) reads padded position (oy s + ky, ox s + kx), which is plane
// (ky % s, kx % s) at (oy + ky / s, ox + kx / s): for every stride, each output row of a tap is
// one contiguous run of a plane, a branch-free loop the compiler vectorises, in im2col and in
// its adjoint alike. (Stride 1 without padding reads the image itself.)
struct Geometry {
  int c, h, w, k, s, pad, ho, wo;
  int64_t P() const { return int64_t(ho) * wo; }
  int hq() const { return (h + 2 * pad + s - 1) / s; }
  int wq() const { return (w + 2 * pad + s - 1) / s; }
  int64_t PlaneSize() const { return int64_t(hq()) * wq(); }
  bool direct() const { return s == 1 && pad == 0; }
  // floats of one image's planes, rounded up to 64 bytes (none when direct)
  int64_t SplitSize() const { return direct() ? 0 : (int64_t(c) * s * s * PlaneSize() + 15) / 16 * 16; }
  // where tap (ky, kx) of output (0, 0) of channel ci lies in the planes
  int64_t TapOffset(int ci, int ky, int kx) const {
    return ((int64_t(ci) * s + ky % s) * s + kx % s) * PlaneSize() + int64_t(ky / s) * wq() + kx / s;
  }
  // visits every image position: f(index in the image, index in the planes); per row, the
  // columns of one phase at a time (x + pad = px mod s), so there is no division per pixel
  template <typename F>
  void ForEachPixel(F&& f) const {
    for (int ci = 0; ci < c; ++ci)
      for (int y = 0; y < h; ++y) {
        const int iy = y + pad;
        const int64_t plane_row = ((int64_t(ci) * s + iy % s) * s) * PlaneSize() + int64_t(iy / s) * wq();
        const int64_t image_row = (int64_t(ci) * h + y) * w;
        for (int px = 0; px < s; ++px) {
          const int x0 = ((px - pad) % s + s) % s;  // the first x of this phase
          int64_t q = plane_row + px * PlaneSize() + (x0 + pad) / s;
          for (int x = x0; x < w; x += s, ++q) f(image_row + x, q);
        }
      }
  }
};

// one image into its planes, and (the adjoint's last step) the planes' image positions back out
void Split(const Geometry& g, const float* __restrict x, float* __restrict xq) {
  std::fill(xq, xq + g.SplitSize(), 0.f);
  g.ForEachPixel([&](int64_t i, int64_t q) { xq[q] = x[i]; });
}
void Merge(const Geometry& g, const float* __restrict xq, float* __restrict x) {
  g.ForEachPixel([&](int64_t i, int64_t q) { x[i] = xq[q]; });
}

// xq: one image's planes; cols: [P, c*k*k] column-major (ld P)
void Im2Col(const Geometry& g, const float* __restrict xq, float* __restrict cols) {
  const int64_t P = g.P(), wq = g.direct() ? g.w : g.wq();
  for (int ci = 0; ci < g.c; ++ci)
    for (int ky = 0; ky < g.k; ++ky)
      for (int kx = 0; kx < g.k; ++kx) {
        float* dst = cols + (int64_t(ci * g.k + ky) * g.k + kx) * P;
        const float* src = xq + (g.direct() ? (int64_t(ci) * g.h + ky) * g.w + kx : g.TapOffset(ci, ky, kx));
        for (int oy = 0; oy < g.ho; ++oy, dst += g.wo, src += wq)
          for (int ox = 0; ox < g.wo; ++ox) dst[ox] = src[ox];
      }
}

// The adjoint: dxq (one image's planes, overwritten) = the sum of the taps of dcols.
void Col2Im(const Geometry& g, const float* __restrict dcols, float* __restrict dxq) {
  const int64_t P = g.P(), wq = g.direct() ? g.w : g.wq();
  std::fill(dxq, dxq + (g.direct() ? int64_t(g.c) * g.h * g.w : g.SplitSize()), 0.f);
  for (int ci = 0; ci < g.c; ++ci)
    for (int ky = 0; ky < g.k; ++ky)
      for (int kx = 0; kx < g.k; ++kx) {
        const float* src = dcols + (int64_t(ci * g.k + ky) * g.k + kx) * P;
        float* dst = dxq + (g.direct() ? (int64_t(ci) * g.h + ky) * g.w + kx : g.TapOffset(ci, ky, kx));
        for (int oy = 0; oy < g.ho; ++oy, src += g.wo, dst += wq)
          for (int ox = 0; ox < g.wo; ++ox) dst[ox] += src[ox];
      }
}

}  // namespace

Conv2d::Conv2d(ImageShape in, int out_channels, int kernel, int stride, int padding)
    : in_(in), k_(kernel), stride_(stride), pad_(padding) {
  FDB_CHECK(in.c > 0 && in.h > 0 && in.w > 0 && out_channels > 0);
  FDB_CHECK(kernel > 0 && stride > 0 && padding >= 0);
  FDB_CHECK_MSG(in.h + 2 * padding >= kernel && in.w + 2 * padding >= kernel,
                "Conv2d: kernel " + std::to_string(kernel) + " larger than the padded " +
                    std::to_string(in.h) + "x" + std::to_string(in.w) + " image");
  out_ = {out_channels, (in.h + 2 * padding - kernel) / stride + 1, (in.w + 2 * padding - kernel) / stride + 1};
  FDB_CHECK(int64_t(in.c) * kernel * kernel < std::numeric_limits<int>::max());
}

void Conv2d::Register(ParamLayout& layout, const std::string& name) {
  w_ = layout.Add(name + ".w", out_.c, in_.c * k_ * k_);
  b_ = layout.Add(name + ".b", out_.c, 1);
}

void Conv2d::Init(float* p, core::Rng& rng) const {
  const float bound = 1.0f / std::sqrt(float(in_.c * k_ * k_));
  FillUniform(p, w_, bound, rng);
  FillUniform(p, b_, bound, rng);
}

void Conv2d::Forward(const float* p, const Mat& x, Mat& y, Cache& cache) const {
  FDB_CHECK(x.rows() == in_.size());
  FDB_CHECK(w_.rows == out_.c && w_.cols == in_.c * k_ * k_);
  const Geometry g{in_.c, in_.h, in_.w, k_, stride_, pad_, out_.h, out_.w};
  const int64_t B = x.cols(), P = g.P(), ckk = w_.cols, cout = out_.c;
  y.resize(out_.size(), B);
  cache.cols.resize(P * ckk, B);
  const float* w = p + w_.offset;
  const float* bias = p + b_.offset;
  // each image's phase planes
  const int64_t split = g.SplitSize();
  GrowScratch(cache.scratch, split * B);
#pragma omp parallel for schedule(static) num_threads(Threads()) if (Parallel(B, P * ckk * cout))
  for (int64_t b = 0; b < B; ++b) {
    float* cols = cache.cols.col(b).data();
    float* yb = y.col(b).data();
    const float* xq = x.col(b).data();
    if (split) {
      float* buf = cache.scratch.data() + b * split;
      Split(g, xq, buf);
      xq = buf;
    }
    Im2Col(g, xq, cols);
    for (int64_t co = 0; co < cout; ++co) std::fill(yb + co * P, yb + (co + 1) * P, bias[co]);
    Gemm(Trans::kNo, Trans::kYes, P, cout, ckk, cols, P, w, cout, yb, P, /*accumulate=*/true);
  }
}

void Conv2d::Backward(const float* p, const Mat& x, const Mat& dy, Cache& cache, float* grad,
                      Mat* dx) const {
  const Geometry g{in_.c, in_.h, in_.w, k_, stride_, pad_, out_.h, out_.w};
  const int64_t B = x.cols(), P = g.P(), ckk = w_.cols, cout = out_.c;
  FDB_CHECK(x.rows() == in_.size() && dy.rows() == out_.size() && dy.cols() == B);
  FDB_CHECK_MSG(cache.cols.rows() == P * ckk && cache.cols.cols() == B,
                "Conv2d::Backward needs the cache of a Forward on the same batch");
  // db and dW: the images in index order
  auto gb = ViewVec(grad, b_);
  float* gw = grad + w_.offset;
  for (int64_t b = 0; b < B; ++b) {
    const float* dyb = dy.col(b).data();
    gb += CMapMat(dyb, P, cout).colwise().sum().transpose();
    Gemm(Trans::kYes, Trans::kNo, cout, ckk, P, dyb, P, cache.cols.col(b).data(), P, gw, cout,
         /*accumulate=*/true);
  }
  if (!dx) return;
  // scratch: W^T [ckk, cout], one dcols block [P, ckk] per image, then each image's planes
  const int64_t wt_size = (ckk * cout + 15) / 16 * 16, dcols_size = (P * ckk + 15) / 16 * 16;
  const int64_t split = g.SplitSize();
  GrowScratch(cache.scratch, wt_size + (dcols_size + split) * B);
  float* wt = cache.scratch.data();
  MapMat(wt, ckk, cout) = View(p, w_).transpose();
  dx->resize(in_.size(), B);
#pragma omp parallel for schedule(static) num_threads(Threads()) if (Parallel(B, P * ckk * cout))
  for (int64_t b = 0; b < B; ++b) {
    float* dcols = wt + wt_size + b * dcols_size;
    Gemm(Trans::kNo, Trans::kYes, P, ckk, cout, dy.col(b).data(), P, wt, ckk, dcols, P,
         /*accumulate=*/false);
    if (split) {
      float* dxq = wt + wt_size + dcols_size * B + b * split;
      Col2Im(g, dcols, dxq);
      Merge(g, dxq, dx->col(b).data());
    } else {
      Col2Im(g, dcols, dx->col(b).data());
    }
  }
}

void GlobalAvgPool(ImageShape in, const Mat& x, Mat& y) {
  FDB_CHECK(x.rows() == in.size());
  const int64_t hw = int64_t(in.h) * in.w;
  const float inv = 1.0f / float(hw);
  y.resize(in.c, x.cols());
  for (int64_t b = 0; b < x.cols(); ++b)
    for (int c = 0; c < in.c; ++c) y(c, b) = x.col(b).segment(c * hw, hw).sum() * inv;
}

void GlobalAvgPoolBackward(ImageShape in, const Mat& dy, Mat& dx) {
  FDB_CHECK(dy.rows() == in.c);
  const int64_t hw = int64_t(in.h) * in.w;
  const float inv = 1.0f / float(hw);
  dx.resize(in.size(), dy.cols());
  for (int64_t b = 0; b < dy.cols(); ++b)
    for (int c = 0; c < in.c; ++c) dx.col(b).segment(c * hw, hw).setConstant(dy(c, b) * inv);
}

namespace {
// linspace(-1, 1, n)[i] (numpy's: a single point is -1)
float Linspace(int i, int n) { return n == 1 ? -1.f : -1.f + 2.f * float(i) / float(n - 1); }
}  // namespace

SpatialSoftmax::SpatialSoftmax(ImageShape in) : in_(in) {
  FDB_CHECK(in.c > 0 && in.h > 0 && in.w > 0);
}

void SpatialSoftmax::Register(ParamLayout& layout, const std::string& name) {
  log_temp_ = layout.Add(name + ".log_temperature", 1, 1);
}

void SpatialSoftmax::Init(float* p) const { p[log_temp_.offset] = 0.f; }

void SpatialSoftmax::Forward(const float* p, const Mat& x, Mat& y, Cache& cache) const {
  FDB_CHECK(x.rows() == in_.size());
  const int64_t B = x.cols(), hw = int64_t(in_.h) * in_.w;
  const float inv_t = std::exp(-p[log_temp_.offset]);
  y.resize(out_dim(), B);
  cache.softmax.resize(x.rows(), B);
  ForColumnChunks(B, [&](int64_t first, int64_t count) {
    for (int64_t b = first; b < first + count; ++b)
      for (int c = 0; c < in_.c; ++c) {
        const float* xc = x.col(b).data() + c * hw;
        float* a = cache.softmax.col(b).data() + c * hw;
        float mx = xc[0] * inv_t;
        for (int64_t i = 1; i < hw; ++i) mx = std::max(mx, xc[i] * inv_t);
        float sum = 0.f;
        for (int64_t i = 0; i < hw; ++i) {
          a[i] = std::exp(xc[i] * inv_t - mx);
          sum += a[i];
        }
        const float inv_sum = 1.f / sum;
        float ex = 0.f, ey = 0.f;
        for (int yy = 0; yy < in_.h; ++yy) {
          float row = 0.f, rowx = 0.f;
          for (int xx = 0; xx < in_.w; ++xx) {
            float& ai = a[int64_t(yy) * in_.w + xx];
            ai *= inv_sum;
            row += ai;
            rowx += ai * Linspace(xx, in_.w);
          }
          ex += rowx;
          ey += row * Linspace(yy, in_.h);
        }
        y(2 * c, b) = ex;
        y(2 * c + 1, b) = ey;
      }
  });
}

void SpatialSoftmax::Backward(const float* p, const Mat& x, const Mat& dy, Cache& cache, float* grad,
                              Mat* dx) const {
  const int64_t B = x.cols(), hw = int64_t(in_.h) * in_.w;
  FDB_CHECK(x.rows() == in_.size() && dy.rows() == out_dim() && dy.cols() == B);
  FDB_CHECK(cache.softmax.rows() == x.rows() && cache.softmax.cols() == B);
  const float inv_t = std::exp(-p[log_temp_.offset]);
  if (dx) dx->resize(x.rows(), B);
  // per column partial sums of dL/dlog_temperature, added in column order afterwards
  Vec dlogt(B);
  ForColumnChunks(B, [&](int64_t first, int64_t count) {
    for (int64_t b = first; b < first + count; ++b) {
      double dt = 0;
      for (int c = 0; c < in_.c; ++c) {
        const float* a = cache.softmax.col(b).data() + c * hw;
        const float* xc = x.col(b).data() + c * hw;
        const float gx = dy(2 * c, b), gy = dy(2 * c + 1, b);
        // <a, g> with g_i = gx px_i + gy py_i
        float ag = 0.f;
        for (int yy = 0; yy < in_.h; ++yy) {
          const float py = Linspace(yy, in_.h);
          for (int xx = 0; xx < in_.w; ++xx)
            ag += a[int64_t(yy) * in_.w + xx] * (gx * Linspace(xx, in_.w) + gy * py);
        }
        float* dxc = dx ? dx->col(b).data() + c * hw : nullptr;
        float dtc = 0.f;
        for (int yy = 0; yy < in_.h; ++yy) {
          const float py = Linspace(yy, in_.h);
          for (int xx = 0; xx < in_.w; ++xx) {
            const int64_t i = int64_t(yy) * in_.w + xx;
            // dL/dz_i for the logits z = x / T
            const float dz = a[i] * (gx * Linspace(xx, in_.w) + gy * py - ag);
            if (dxc) dxc[i] = dz * inv_t;
            dtc += dz * xc[i];
          }
        }
        dt += double(dtc);
      }
      // z = x exp(-s): dz/ds = -z
      dlogt[b] = float(-dt * inv_t);
    }
  });
  float total = 0.f;
  for (int64_t b = 0; b < B; ++b) total += dlogt[b];
  grad[log_temp_.offset] += total;
}

}  // namespace fdb::nn
