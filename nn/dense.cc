#include "nn/dense.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "nn/gemm.h"
#include "nn/gru.h"
#include "nn/init.h"
#include "nn/lstm.h"
#include "nn/threads.h"
#include "nn/transformer.h"

namespace fdb::nn {

Activation ParseActivation(const std::string& name) {
  if (name == "identity") return Activation::kIdentity;
  if (name == "relu") return Activation::kRelu;
  if (name == "tanh") return Activation::kTanh;
  if (name == "sigmoid") return Activation::kSigmoid;
  throw Error("unknown activation '" + name + "' (expected identity, relu, tanh or sigmoid)");
}

namespace {
template <typename X>
void Apply(Activation act, X&& y) {
  switch (act) {
    case Activation::kIdentity: break;
    case Activation::kRelu: y = y.cwiseMax(0.f); break;
    case Activation::kTanh: TanhInPlace(y); break;
    case Activation::kSigmoid: SigmoidInPlace(y); break;
  }
}
// dz = dy * act'(z), expressed through the output y
void ActivationBackward(Activation act, const Mat& y, const Mat& dy, Mat& dz) {
  switch (act) {
    case Activation::kIdentity: dz = dy; break;
    case Activation::kRelu: dz.array() = dy.array() * (y.array() > 0.f).cast<float>(); break;
    case Activation::kTanh: dz.array() = dy.array() * (1.f - y.array().square()); break;
    case Activation::kSigmoid: dz.array() = dy.array() * y.array() * (1.f - y.array()); break;
  }
}
}  // namespace

Dense::Dense(int in, int out, Activation act) : in_(in), out_(out), act_(act) {
  FDB_CHECK(in > 0 && out > 0);
}

void Dense::Register(ParamLayout& layout, const std::string& name) {
  w_ = layout.Add(name + ".w", out_, in_);
  b_ = layout.Add(name + ".b", out_, 1);
}

void Dense::Init(float* p, core::Rng& rng) const {
  const float bound = 1.0f / std::sqrt(float(in_));
  FillUniform(p, w_, bound, rng);
  FillUniform(p, b_, bound, rng);
}

void Dense::Forward(const float* p, const Mat& x, Mat& y) const {
  FDB_CHECK(x.rows() == in_);
  y.resize(out_, x.cols());
  y.noalias() = View(p, w_) * x;
  y.colwise() += ViewVec(p, b_);
  Apply(act_, y);
}

void Dense::Backward(const float* p, const Mat& x, const Mat& y, const Mat& dy, float* grad,
                     Mat* dx, Mat& dz) const {
  ActivationBackward(act_, y, dy, dz);
  View(grad, w_).noalias() += dz * x.transpose();
  ViewVec(grad, b_) += dz.rowwise().sum();
  if (dx) dx->noalias() = View(p, w_).transpose() * dz;
}

Mlp::Mlp(std::vector<int> dims, Activation hidden_act, Activation out_act) {
  FDB_CHECK(dims.size() >= 2);
  for (size_t i = 0; i + 1 < dims.size(); ++i)
    layers_.emplace_back(dims[i], dims[i + 1], i + 2 == dims.size() ? out_act : hidden_act);
}

void Mlp::Register(ParamLayout& layout, const std::string& name) {
  for (size_t i = 0; i < layers_.size(); ++i) layers_[i].Register(layout, name + "." + std::to_string(i));
}

void Mlp::Init(float* p, core::Rng& rng) const {
  for (const auto& l : layers_) l.Init(p, rng);
}

const Mat& Mlp::Forward(const float* p, const Mat& x, Cache& c) const {
  c.act.resize(layers_.size());
  for (size_t i = 0; i < layers_.size(); ++i) layers_[i].Forward(p, i == 0 ? x : c.act[i - 1], c.act[i]);
  return c.act.back();
}

void Mlp::Backward(const float* p, const Mat& x, const Mat& dy, Cache& c, float* grad,
                   Mat* dx) const {
  c.dcur = dy;
  for (size_t i = layers_.size(); i-- > 0;) {
    const Mat& in = i == 0 ? x : c.act[i - 1];
    Mat* dprev = i == 0 ? dx : &c.dnext;
    layers_[i].Backward(p, in, c.act[i], c.dcur, grad, dprev, c.scratch);
    if (i > 0) std::swap(c.dcur, c.dnext);
  }
}

void MlpBackbone::Forward(const float* p, const Mat& x, int T, int B, Mat& y, SeqCache&) const {
  FDB_CHECK(x.cols() == int64_t(T) * B);
  dense_.Forward(p, x, y);
}

void MlpBackbone::Backward(const float* p, const Mat& x, const Mat& dy, int, int, SeqCache& cache,
                           float* grad, Mat* dx) const {
  // the output is needed for relu'; recompute it (cheap next to the GEMMs)
  Mat& y = cache.at(0);
  dense_.Forward(p, x, y);
  dense_.Backward(p, x, y, dy, grad, dx, cache.at(1));
}

StreamState MlpBackbone::NewStream(int capacity) const {
  StreamState s;
  s.capacity = capacity;
  return s;
}

void MlpBackbone::Step(const float* p, const float* x, StreamState& s, float* yp) const {
  MapVec y(yp, h_);
  y.noalias() = View(p, dense_.w()) * CMapVec(x, d_);
  y += ViewVec(p, dense_.b());
  y = y.cwiseMax(0.f);
  ++s.t;
}

void GatherColumns(const Mat& x, const std::vector<int64_t>& gather, Mat& out) {
  for (int64_t g : gather) FDB_CHECK_MSG(g < x.cols(), "GatherColumns: index " + std::to_string(g) +
                                                           " past the " + std::to_string(x.cols()) + " columns");
  out.resize(x.rows(), int64_t(gather.size()));
  const int64_t n = int64_t(gather.size());
#pragma omp parallel for schedule(static) num_threads(Threads())
  for (int64_t c = 0; c < n; ++c) {
    if (gather[size_t(c)] >= 0) out.col(c) = x.col(gather[size_t(c)]);
    else out.col(c).setZero();
  }
}

void ScatterAddColumns(const Mat& d, const std::vector<int64_t>& gather, int64_t n, Mat& acc) {
  FDB_CHECK(d.cols() >= int64_t(gather.size()));
  acc.setZero(d.rows(), n);
  const int64_t rows = d.rows(), block = 64;
  const int64_t blocks = (rows + block - 1) / block;
#pragma omp parallel for schedule(static) num_threads(Threads())
  for (int64_t r = 0; r < blocks; ++r) {
    const int64_t r0 = r * block, nr = std::min(block, rows - r0);
    for (size_t c = 0; c < gather.size(); ++c)
      if (gather[c] >= 0) acc.col(gather[c]).segment(r0, nr) += d.col(int64_t(c)).segment(r0, nr);
  }
}

void KeepColumns(Mat& m, const std::vector<int>& keep, int T, int B) {
  const int64_t nk = int64_t(keep.size());
  FDB_CHECK(T >= 0 && B >= 0 && m.cols() >= int64_t(T) * B && nk <= B);
  for (size_t j = 0; j < keep.size(); ++j)
    FDB_CHECK(keep[j] >= 0 && keep[j] < B && (j == 0 || keep[j] > keep[j - 1]));
  // destination t * nk + j never exceeds its source t * B + keep[j], and every later source
  // lies past it, so one increasing pass per row range reads each source before it is written
  const int64_t rows = m.rows(), block = 64;
  const int64_t blocks = (rows + block - 1) / block;
#pragma omp parallel for schedule(static) num_threads(Threads())
  for (int64_t r = 0; r < blocks; ++r) {
    const int64_t r0 = r * block, nr = std::min(block, rows - r0);
    for (int64_t t = 0; t < T; ++t)
      for (int64_t j = 0; j < nk; ++j) {
        const int64_t dst = t * nk + j, src = t * B + keep[size_t(j)];
        if (dst != src) m.col(dst).segment(r0, nr) = m.col(src).segment(r0, nr);
      }
  }
}

bool SequenceModel::KeepSequences(const std::vector<int>&, int, int, SeqCache&) const { return false; }

void SequenceModel::ForwardGathered(const float* params, const Mat& x, const std::vector<int64_t>& gather,
                                    int T, int B, Mat& y, SeqCache& cache) const {
  FDB_CHECK(int64_t(gather.size()) == int64_t(T) * B);
  Mat& full = cache.at(SeqCache::kSlots - 1);
  GatherColumns(x, gather, full);
  Forward(params, full, T, B, y, cache);
}

void SequenceModel::BackwardGathered(const float* params, const Mat&, const std::vector<int64_t>& gather,
                                     const Mat& dy, int T, int B, SeqCache& cache, float* grad) const {
  FDB_CHECK(int64_t(gather.size()) == int64_t(T) * B);
  Backward(params, cache.at(SeqCache::kSlots - 1), dy, T, B, cache, grad, nullptr);
}

void ProjectedRecurrence::Forward(const float* p, const Mat& x, int T, int B, Mat& y, SeqCache& cache) const {
  FDB_CHECK(x.rows() == in_dim() && x.cols() == int64_t(T) * B);
  MatMul(View(p, wx_), Trans::kNo, x, Trans::kNo, cache.at(kPre));  // the input projection of every step, one GEMM
  cache.cols = int64_t(T) * B;
  Recur(p, T, B, y, cache);
}

void ProjectedRecurrence::ForwardGathered(const float* p, const Mat& x, const std::vector<int64_t>& gather,
                                          int T, int B, Mat& y, SeqCache& cache) const {
  FDB_CHECK(x.rows() == in_dim() && int64_t(gather.size()) == int64_t(T) * B);
  Mat& proj = cache.at(kProj);
  MatMul(View(p, wx_), Trans::kNo, x, Trans::kNo, proj);  // once per distinct input
  GatherColumns(proj, gather, cache.at(kPre));
  cache.cols = int64_t(T) * B;
  Recur(p, T, B, y, cache);
}

void ProjectedRecurrence::Backward(const float* p, const Mat& x, const Mat& dy, int T, int B,
                                   SeqCache& cache, float* grad, Mat* dx) const {
  FDB_CHECK(x.cols() == int64_t(T) * B);
  BackRecur(p, dy, T, B, cache, grad);
  const auto dpre = cache.at(DPreSlot()).leftCols(x.cols());
  MatMulAdd(dpre, Trans::kNo, x, Trans::kYes, View(grad, wx_));  // dWx of all steps, one GEMM
  if (dx) MatMul(View(p, wx_), Trans::kYes, dpre, Trans::kNo, *dx);
}

void ProjectedRecurrence::BackwardGathered(const float* p, const Mat& x, const std::vector<int64_t>& gather,
                                           const Mat& dy, int T, int B, SeqCache& cache, float* grad) const {
  BackRecur(p, dy, T, B, cache, grad);
  Mat& acc = cache.at(kAcc);
  ScatterAddColumns(cache.at(DPreSlot()), gather, x.cols(), acc);  // summed over each input's copies
  MatMulAdd(acc, Trans::kNo, x, Trans::kYes, View(grad, wx_));
}

bool ProjectedRecurrence::KeepSequences(const std::vector<int>& keep, int T, int B, SeqCache& cache) const {
  FDB_CHECK(cache.cols == int64_t(T) * B);
  for (size_t slot : ColumnSlots()) KeepColumns(cache.at(slot), keep, T, B);
  cache.cols = int64_t(T) * int64_t(keep.size());
  return true;
}

std::unique_ptr<SequenceModel> MakeSequenceModel(const std::string& kind, int in_dim, int hidden) {
  if (in_dim <= 0 || hidden <= 0)
    throw Error("sequence model '" + kind + "': dimensions must be positive (input " +
                std::to_string(in_dim) + ", hidden " + std::to_string(hidden) + ")");
  if (kind == "lstm") return std::make_unique<Lstm>(in_dim, hidden);
  if (kind == "gru") return std::make_unique<Gru>(in_dim, hidden);
  if (kind == "transformer") return std::make_unique<Transformer>(in_dim, hidden);
  if (kind == "mlp") return std::make_unique<MlpBackbone>(in_dim, hidden);
  throw Error("unknown backbone '" + kind + "' (expected lstm, gru, transformer or mlp)");
}

}  // namespace fdb::nn
