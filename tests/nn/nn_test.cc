// Gradient checks for every layer against central finite differences, with a proof that the
// check catches a wrong gradient; masking, streaming and AdamW known answers.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/error.h"
#include "core/random.h"
#include "nn/adamw.h"
#include "nn/dense.h"
#include "nn/gemm.h"
#include "nn/gradcheck.h"
#include "nn/sequence.h"
#include "nn/threads.h"
#include "nn/transformer.h"
#include "tests/nn/test_util.h"

namespace fdb::nn {
namespace {

using testutil::kTol;
using testutil::RandomMat;

// A sequence problem with variable lengths: padded columns carry zero input and zero weight.
struct SeqProblem {
  int T = 6, B = 3, D = 5;
  std::vector<int> lengths{6, 4, 1};
  Mat x, w;  // input [D, T*B], loss weights [out, T*B]
};

SeqProblem MakeProblem(int out) {
  SeqProblem p;
  p.x = RandomMat(p.D, p.T * p.B, 7);
  p.w = RandomMat(out, p.T * p.B, 8);
  for (int t = 0; t < p.T; ++t)
    for (int b = 0; b < p.B; ++b)
      if (t >= p.lengths[b]) {
        p.x.col(t * p.B + b).setZero();
        p.w.col(t * p.B + b).setZero();
      }
  return p;
}

double WeightedSum(const Mat& y, const Mat& w) {
  double s = 0;
  for (int64_t i = 0; i < y.size(); ++i) s += double(y.data()[i]) * w.data()[i];
  return s;
}

struct SeqGrad {
  std::vector<float> params, grad;
  Mat dx;
  std::function<double(const std::vector<float>&)> loss;
  std::function<double(const Mat&)> loss_x;
};

SeqGrad Analytic(const std::string& kind, int hidden = 8) {
  auto model = MakeSequenceModel(kind, 5, hidden);
  ParamLayout layout;
  model->Register(layout);
  SeqGrad r;
  r.params.resize(size_t(layout.size()));
  core::Rng rng(3, "init");
  model->Init(r.params.data(), rng);
  auto prob = std::make_shared<SeqProblem>(MakeProblem(hidden));
  std::shared_ptr<SequenceModel> m(std::move(model));
  SeqCache cache;
  Mat y;
  m->Forward(r.params.data(), prob->x, prob->T, prob->B, y, cache);
  r.grad.assign(r.params.size(), 0.f);
  m->Backward(r.params.data(), prob->x, prob->w, prob->T, prob->B, cache, r.grad.data(), &r.dx);
  r.loss = [m, prob](const std::vector<float>& p) {
    SeqCache c;
    Mat yy;
    m->Forward(p.data(), prob->x, prob->T, prob->B, yy, c);
    return WeightedSum(yy, prob->w);
  };
  auto params = r.params;
  r.loss_x = [m, prob, params](const Mat& x) {
    SeqCache c;
    Mat yy;
    m->Forward(params.data(), x, prob->T, prob->B, yy, c);
    return WeightedSum(yy, prob->w);
  };
  return r;
}

class SequenceGradTest : public ::testing::TestWithParam<std::string> {};

TEST_P(SequenceGradTest, ParamsMatchFiniteDifferences) {
  SeqGrad g = Analytic(GetParam());
  const auto res = CheckGradient(g.loss, g.params, g.grad, 400);
  EXPECT_LT(res.rel_error, kTol) << GetParam() << " max abs " << res.max_abs_error;
}

TEST_P(SequenceGradTest, PerturbedGradientFailsTheCheck) {
  // the check must notice a wrong gradient: scale a tenth of the coordinates by 1.3
  SeqGrad g = Analytic(GetParam());
  auto bad = g.grad;
  for (size_t i = 0; i < bad.size(); i += 10) bad[i] *= 1.3f;
  const auto res = CheckGradient(g.loss, g.params, bad, int(bad.size()));
  EXPECT_GT(res.rel_error, kTol) << GetParam();
  // and a dropped recurrent term (zeroed gradient of the recurrent block)
  auto dropped = g.grad;
  for (size_t i = size_t(8 * 5 * (GetParam() == "mlp" ? 0 : 1)); i < dropped.size() / 2; ++i) dropped[i] = 0;
  EXPECT_GT(CheckGradient(g.loss, g.params, dropped, int(bad.size())).rel_error, kTol);
}

TEST_P(SequenceGradTest, InputGradientMatchesFiniteDifferences) {
  SeqGrad g = Analytic(GetParam());
  const auto prob = MakeProblem(8);
  std::vector<float> xv(prob.x.data(), prob.x.data() + prob.x.size());
  std::vector<float> dxv(g.dx.data(), g.dx.data() + g.dx.size());
  auto loss = [&](const std::vector<float>& v) {
    return g.loss_x(Eigen::Map<const Mat>(v.data(), prob.D, prob.T * prob.B));
  };
  EXPECT_LT(CheckGradient(loss, xv, dxv, int(xv.size())).rel_error, kTol);
}

TEST_P(SequenceGradTest, PaddingDoesNotChangeValidOutputsAndStepMatchesForward) {
  auto m = MakeSequenceModel(GetParam(), 5, 8);
  ParamLayout layout;
  m->Register(layout);
  std::vector<float> p(size_t(layout.size()));
  core::Rng rng(4, "init");
  m->Init(p.data(), rng);
  const int T = 7;
  Mat x1 = RandomMat(5, T, 11);
  // batch of 2: sequence 0 is x1 truncated to 4 steps (padded with garbage), sequence 1 is x1
  Mat xb(5, 2 * T);
  Mat junk = RandomMat(5, T, 12, 5.f);
  for (int t = 0; t < T; ++t) {
    xb.col(2 * t) = t < 4 ? Vec(x1.col(t)) : Vec(junk.col(t));
    xb.col(2 * t + 1) = x1.col(t);
  }
  SeqCache c;
  Mat yb, y1;
  m->Forward(p.data(), xb, T, 2, yb, c);
  m->Forward(p.data(), x1, T, 1, y1, c);
  auto stream = m->NewStream(T);
  Vec ys(m->out_dim());
  for (int t = 0; t < T; ++t) {
    m->Step(p.data(), x1.col(t).data(), stream, ys.data());
    EXPECT_LT((ys - y1.col(t)).cwiseAbs().maxCoeff(), 1e-5) << "step " << t;
    EXPECT_LT((yb.col(2 * t + 1) - y1.col(t)).cwiseAbs().maxCoeff(), 1e-5);
    if (t < 4) {
      EXPECT_LT((yb.col(2 * t) - y1.col(t)).cwiseAbs().maxCoeff(), 1e-5);
    }
  }
}

// A backbone of input 5 and hidden 8 with parameters drawn from `seed`.
struct InitModel {
  std::unique_ptr<SequenceModel> m;
  std::vector<float> p;
  InitModel(const std::string& kind, uint64_t seed) : m(MakeSequenceModel(kind, 5, 8)) {
    ParamLayout layout;
    m->Register(layout);
    p.resize(size_t(layout.size()));
    core::Rng rng(seed, "init");
    m->Init(p.data(), rng);
  }
};

// Sliding contexts over n distinct inputs: sequence b holds input (mul * b + t) % n at the
// steps t <= b % span, and zero padding after them.
std::vector<int64_t> SlidingGather(int T, int B, int n, int mul, int span) {
  std::vector<int64_t> gather(size_t(T * B), -1);
  for (int b = 0; b < B; ++b)
    for (int t = 0; t < T; ++t)
      if (t <= b % span) gather[size_t(t * B + b)] = (mul * b + t) % n;
  return gather;
}

void ExpectSameGradient(const std::vector<float>& want, const std::vector<float>& got, const std::string& what) {
  double diff = 0, norm = 0;
  for (size_t i = 0; i < want.size(); ++i) {
    diff = std::max(diff, double(std::abs(want[i] - got[i])));
    norm = std::max(norm, double(std::abs(want[i])));
  }
  EXPECT_GT(norm, 0.0) << what;
  EXPECT_LT(diff, 1e-5 * std::max(1.0, norm)) << what;
}

TEST_P(SequenceGradTest, GatheredBatchMatchesMaterialisedAndFiniteDifferences) {
  // 7 distinct inputs reused by a T = 4, B = 6 batch (sliding contexts, repeats, padding)
  InitModel im(GetParam(), 5);
  auto& m = im.m;
  std::vector<float>& p = im.p;
  const int T = 4, B = 6;
  const Mat x = RandomMat(5, 7, 21);
  const std::vector<int64_t> gather = SlidingGather(T, B, 7, 1, 5);
  Mat full(5, T * B);
  for (int c = 0; c < T * B; ++c)
    full.col(c) = gather[size_t(c)] >= 0 ? Vec(x.col(gather[size_t(c)])) : Vec::Zero(5);
  const Mat w = RandomMat(8, T * B, 22);
  SeqCache c1, c2;
  Mat y1, y2;
  m->Forward(p.data(), full, T, B, y1, c1);
  m->ForwardGathered(p.data(), x, gather, T, B, y2, c2);
  EXPECT_LT((y1 - y2).cwiseAbs().maxCoeff(), 1e-5);
  std::vector<float> g1(p.size(), 0.f), g2(p.size(), 0.f);
  m->Backward(p.data(), full, w, T, B, c1, g1.data(), nullptr);
  m->BackwardGathered(p.data(), x, gather, w, T, B, c2, g2.data());
  ExpectSameGradient(g1, g2, GetParam());
  std::shared_ptr<SequenceModel> sm(std::move(m));
  auto loss = [&](const std::vector<float>& q) {
    SeqCache c;
    Mat yy;
    sm->ForwardGathered(q.data(), x, gather, T, B, yy, c);
    return WeightedSum(yy, w);
  };
  EXPECT_LT(CheckGradient(loss, p, g2, 400).rel_error, kTol) << GetParam();
}

TEST_P(SequenceGradTest, BackwardOverKeptSequencesEqualsTheWholeBatchWithZerosElsewhere) {
  // Only sequences 1, 4 and 5 of 7 carry a gradient; after KeepSequences the narrowed backward
  // must give the whole batch's gradient (the others contribute exact zeros), and a second
  // training step on the same cache objects must still be right (no stale widths).
  InitModel im(GetParam(), 7);
  auto& m = im.m;
  std::vector<float>& p = im.p;
  const int T = 4, B = 7;
  const Mat x = RandomMat(5, 9, 31);
  const std::vector<int64_t> gather = SlidingGather(T, B, 9, 2, 4);
  const std::vector<int> keep = {1, 4, 5};
  Mat w = RandomMat(8, T * B, 32);
  for (int b = 0; b < B; ++b)
    if (std::find(keep.begin(), keep.end(), b) == keep.end())
      for (int t = 0; t < T; ++t) w.col(t * B + b).setZero();
  SeqCache whole, kept;
  Mat y1, y2, w_kept(8, T * int(keep.size()));
  std::vector<int64_t> gather_kept;
  for (int t = 0; t < T; ++t)
    for (int b : keep) {
      w_kept.col(int64_t(gather_kept.size())) = w.col(t * B + b);
      gather_kept.push_back(gather[size_t(t * B + b)]);
    }
  for (int round = 0; round < 2; ++round) {
    m->ForwardGathered(p.data(), x, gather, T, B, y1, whole);
    m->ForwardGathered(p.data(), x, gather, T, B, y2, kept);
    std::vector<float> g1(p.size(), 0.f), g2(p.size(), 0.f);
    m->BackwardGathered(p.data(), x, gather, w, T, B, whole, g1.data());
    const bool narrowed = m->KeepSequences(keep, T, B, kept);
    EXPECT_EQ(narrowed, GetParam() == std::string("lstm") || GetParam() == std::string("gru"));
    if (narrowed) m->BackwardGathered(p.data(), x, gather_kept, w_kept, T, int(keep.size()), kept, g2.data());
    else m->BackwardGathered(p.data(), x, gather, w, T, B, kept, g2.data());
    ExpectSameGradient(g1, g2, std::string(GetParam()) + " round " + std::to_string(round));
    for (size_t i = 0; i < p.size(); ++i) p[i] -= 0.1f * g1[i];  // a different point next round
  }
}

TEST(KeepColumns, MovesTheKeptColumnsOfEveryStepToTheFrontAndRejectsBadIndices) {
  const int T = 3, B = 4;
  Mat m(2, T * B + 1);
  for (int c = 0; c < m.cols(); ++c) m.col(c) << float(c), float(100 + c);
  KeepColumns(m, {0, 2, 3}, T, B);
  const std::vector<int> want = {0, 2, 3, 4, 6, 7, 8, 10, 11};
  for (int c = 0; c < 9; ++c) {
    EXPECT_EQ(m(0, c), float(want[size_t(c)])) << c;
    EXPECT_EQ(m(1, c), float(100 + want[size_t(c)])) << c;
  }
  EXPECT_EQ(m(0, 12), 12.f);  // past the batch: untouched
  GTEST_FLAG_SET(death_test_style, "threadsafe");  // earlier tests' GEMMs started OpenMP threads
  EXPECT_DEATH_IF_SUPPORTED(KeepColumns(m, {2, 1}, T, B), "");
  EXPECT_DEATH_IF_SUPPORTED(KeepColumns(m, {4}, T, B), "");
}

// op(a) in double, the reference for the float products
Eigen::MatrixXd Op(const Mat& a, Trans t) {
  Eigen::MatrixXd d = a.cast<double>();
  if (t == Trans::kYes) return d.transpose();
  return d;
}

// Every transpose combination, on shapes that are multiples of the register block (32 x 12) and
// shapes that are not, crossing the depth (512) and column (3072) blocks, against double
// precision products;
// accumulation adds to what is there; strided views (blocks of wider matrices) read the right
// elements; k = 0 gives zeros or leaves C alone.
TEST(Gemm, MatchesDoublePrecisionProductsForEveryTransposeAndEdgeShape) {
  struct Shape { int m, n, k; };
  // n < 128 goes through Eigen's product (nn/gemm.h), the others through nn::Gemm's kernel
  const std::vector<Shape> shapes = {{1, 1, 1},      {33, 13, 7},    {32, 12, 512},  {100, 70, 1100},
                                     {100, 170, 1100}, {31, 3100, 5}, {257, 130, 600}, {5, 3085, 513},
                                     {64, 384, 1024}};
  int case_no = 0;
  for (const Shape& sh : shapes) {
    for (Trans ta : {Trans::kNo, Trans::kYes}) {
      for (Trans tb : {Trans::kNo, Trans::kYes}) {
        ++case_no;
        const Mat a = ta == Trans::kNo ? RandomMat(sh.m, sh.k, 100 + case_no) : RandomMat(sh.k, sh.m, 100 + case_no);
        const Mat b = tb == Trans::kNo ? RandomMat(sh.k, sh.n, 200 + case_no) : RandomMat(sh.n, sh.k, 200 + case_no);
        const Eigen::MatrixXd want = Op(a, ta) * Op(b, tb);
        const double tol = 1e-5 * std::sqrt(double(sh.k)) * 4;  // float rounding of k products of N(0,1)
        Mat c;
        MatMul(a, ta, b, tb, c);
        ASSERT_EQ(c.rows(), sh.m);
        ASSERT_EQ(c.cols(), sh.n);
        EXPECT_LT((c.cast<double>() - want).cwiseAbs().maxCoeff(), tol) << sh.m << "x" << sh.n << "x" << sh.k;
        Mat acc = RandomMat(sh.m, sh.n, 300 + case_no);
        const Eigen::MatrixXd before = acc.cast<double>();
        MatMulAdd(a, ta, b, tb, acc);
        EXPECT_LT((acc.cast<double>() - before - want).cwiseAbs().maxCoeff(), tol) << sh.m << "x" << sh.n;
      }
    }
  }
  // strided operands and output: blocks inside wider matrices
  const Mat wide_a = RandomMat(40, 30, 1), wide_b = RandomMat(25, 50, 2);
  Mat wide_c = Mat::Zero(60, 20);
  const auto a = wide_a.block(3, 2, 33, 17);   // op(a) = a: 33 x 17
  const auto b = wide_b.block(4, 5, 17, 14);   // 17 x 14
  MatMulAdd(a, Trans::kNo, b, Trans::kNo, wide_c.block(7, 3, 33, 14));
  const Eigen::MatrixXd want = a.cast<double>() * b.cast<double>();
  EXPECT_LT((wide_c.block(7, 3, 33, 14).cast<double>() - want).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_EQ(wide_c.block(0, 0, 7, 20).cwiseAbs().maxCoeff(), 0.f);   // rows above untouched
  EXPECT_EQ(wide_c.block(40, 0, 20, 20).cwiseAbs().maxCoeff(), 0.f);  // rows below untouched
  EXPECT_EQ(wide_c.block(0, 17, 60, 3).cwiseAbs().maxCoeff(), 0.f);   // columns right untouched
  // k = 0: a product of nothing
  Mat c = Mat::Constant(3, 4, 5.f);
  MatMul(Mat(3, 0), Trans::kNo, Mat(0, 4), Trans::kNo, c);
  EXPECT_EQ(c, Mat::Zero(3, 4));
  Mat keep = Mat::Constant(3, 4, 5.f);
  MatMulAdd(Mat(3, 0), Trans::kNo, Mat(0, 4), Trans::kNo, keep);
  EXPECT_EQ(keep, Mat::Constant(3, 4, 5.f));
  // mismatched inner dimensions are a programming error (re-executed death tests: the GEMMs
  // above may have started OpenMP threads, which a plain fork would copy mid-flight)
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_DEATH_IF_SUPPORTED(MatMul(Mat(3, 4), Trans::kNo, Mat(5, 2), Trans::kNo, c), "");
  EXPECT_DEATH_IF_SUPPORTED(MatMulAdd(Mat(3, 4), Trans::kNo, Mat(4, 2), Trans::kNo, keep), "");
}

// The sums' order is fixed by the blocking, not by the threads: one and two threads give the
// same bits, on a product large enough to be split (several column and depth blocks).
TEST(Gemm, SameBitsOnOneAndTwoThreads) {
  const Mat a = RandomMat(300, 1100, 5), b = RandomMat(3200, 1100, 6);
  const int old = SetThreads(1);
  Mat one, two;
  MatMul(a, Trans::kNo, b, Trans::kYes, one);
  SetThreads(2);
  MatMul(a, Trans::kNo, b, Trans::kYes, two);
  SetThreads(old);
  ASSERT_EQ(one.rows(), 300);
  EXPECT_EQ(std::memcmp(one.data(), two.data(), size_t(one.size()) * sizeof(float)), 0);
}

// The sums every nn::Gemm kernel (AVX-512, AVX2, portable) computes, in their order: per element,
// depth blocks of 512, each summed from zero with one fused multiply-add per p, sequentially, and
// added to C in block order (the first block overwrites C unless accumulating).
void ReferenceGemm(Trans ta, Trans tb, int64_t m, int64_t n, int64_t k, const Mat& a, const Mat& b, Mat& c,
                   bool accumulate) {
  constexpr int64_t kKc = 512;
  for (int64_t j = 0; j < n; ++j) {
    for (int64_t i = 0; i < m; ++i) {
      float out = accumulate ? c(i, j) : 0.f;
      for (int64_t p0 = 0; p0 < k; p0 += kKc) {
        float acc = 0.f;
        for (int64_t p = p0; p < std::min(k, p0 + kKc); ++p) {
          const float x = ta == Trans::kNo ? a(i, p) : a(p, i), y = tb == Trans::kNo ? b(p, j) : b(j, p);
          acc = std::fmaf(x, y, acc);
        }
        out = p0 == 0 && !accumulate ? acc : out + acc;
      }
      c(i, j) = out;
    }
  }
}

// nn::Gemm (called directly, so narrow products do not go to Eigen) gives exactly the reference's
// bits, on full and edge tiles (m, n, k not multiples of 32, 12 or 512; k across depth blocks; n
// across the 3072-column block), for every transpose, overwriting and accumulating, on one and on
// two threads.
TEST(Gemm, BitwiseEqualToTheFusedMultiplyAddReferenceOnEveryThreadCount) {
  struct Shape { int64_t m, n, k; };
  const std::vector<Shape> shapes = {{1, 1, 1},     {33, 13, 7},     {32, 12, 512}, {37, 29, 1100},
                                     {64, 130, 513}, {257, 25, 1025}, {70, 3100, 600}};
  const int old = SetThreads(1);
  int case_no = 0;
  for (const Shape& sh : shapes) {
    for (Trans ta : {Trans::kNo, Trans::kYes}) {
      for (Trans tb : {Trans::kNo, Trans::kYes}) {
        ++case_no;
        const Mat a = ta == Trans::kNo ? RandomMat(int(sh.m), int(sh.k), 500 + case_no)
                                       : RandomMat(int(sh.k), int(sh.m), 500 + case_no);
        const Mat b = tb == Trans::kNo ? RandomMat(int(sh.k), int(sh.n), 600 + case_no)
                                       : RandomMat(int(sh.n), int(sh.k), 600 + case_no);
        const Mat c0 = RandomMat(int(sh.m), int(sh.n), 700 + case_no);
        for (bool accumulate : {false, true}) {
          Mat want = c0;
          ReferenceGemm(ta, tb, sh.m, sh.n, sh.k, a, b, want, accumulate);
          for (int threads : {1, 2}) {
            SetThreads(threads);
            Mat got = c0;
            Gemm(ta, tb, sh.m, sh.n, sh.k, a.data(), a.rows(), b.data(), b.rows(), got.data(), got.rows(),
                 accumulate);
            EXPECT_EQ(std::memcmp(got.data(), want.data(), size_t(want.size()) * sizeof(float)), 0)
                << sh.m << "x" << sh.n << "x" << sh.k << " ta " << int(ta) << " tb " << int(tb) << " acc "
                << accumulate << " threads " << threads;
          }
        }
      }
    }
  }
  SetThreads(old);
}

INSTANTIATE_TEST_SUITE_P(AllBackbones, SequenceGradTest,
                         ::testing::Values("lstm", "gru", "transformer", "mlp"));

TEST(Dense, EveryActivationMatchesFiniteDifferences) {
  for (auto act : {Activation::kIdentity, Activation::kRelu, Activation::kTanh, Activation::kSigmoid}) {
    Mlp mlp({4, 6, 3}, act, act);
    ParamLayout layout;
    mlp.Register(layout, "mlp");
    std::vector<float> p(size_t(layout.size()));
    core::Rng rng(5, "init");
    mlp.Init(p.data(), rng);
    const Mat x = RandomMat(4, 9, 13);
    const Mat w = RandomMat(3, 9, 14);
    Mlp::Cache c;
    mlp.Forward(p.data(), x, c);
    std::vector<float> g(p.size(), 0.f);
    Mat dx;
    mlp.Backward(p.data(), x, w, c, g.data(), &dx);
    auto loss = [&](const std::vector<float>& pp) {
      Mlp::Cache cc;
      return WeightedSum(mlp.Forward(pp.data(), x, cc), w);
    };
    EXPECT_LT(CheckGradient(loss, p, g, int(p.size())).rel_error, kTol) << int(act);
    auto bad = g;
    bad[0] += 0.5f * (std::abs(bad[0]) + 0.1f);
    bad[bad.size() - 1] *= -1.f;
    EXPECT_GT(CheckGradient(loss, p, bad, int(p.size())).rel_error, kTol) << int(act);
  }
}

TEST(Dense, ParseActivationRejectsUnknown) {
  EXPECT_EQ(ParseActivation("relu"), Activation::kRelu);
  EXPECT_THROW(ParseActivation("gelu"), Error);
  EXPECT_THROW(MakeSequenceModel("rnn", 4, 4), Error);
  EXPECT_THROW(MakeSequenceModel("lstm", 0, 4), Error);
}

TEST(ParamLayout, BlocksAreContiguousInOrder) {
  ParamLayout l;
  const Slot a = l.Add("a", 2, 3), b = l.Add("b", 4, 1);
  EXPECT_EQ(a.offset, 0);
  EXPECT_EQ(b.offset, 16);  // blocks start on 64-byte boundaries
  EXPECT_EQ(l.size(), 20);
  std::vector<float> v(20);
  View(v.data(), b)(2, 0) = 5.f;
  EXPECT_EQ(v[18], 5.f);
}

TEST(AdamW, FirstStepsMatchHandComputation) {
  AdamWOptions o;
  o.lr = 0.1f;
  o.weight_decay = 0.5f;
  AdamW opt(2, o);
  std::vector<float> p{1.f, -2.f};
  const std::vector<float> g{0.5f, -0.25f};
  opt.Step(p.data(), g.data());
  // step 1: p *= (1 - 0.05); m_hat = g, v_hat = g^2 -> p -= lr * sign(g) (up to eps)
  EXPECT_NEAR(p[0], 0.95f - 0.1f, 1e-6);
  EXPECT_NEAR(p[1], -1.9f + 0.1f, 1e-6);
  opt.Step(p.data(), g.data());
  // step 2 with the same gradient: m_hat = g, v_hat = g^2 again
  EXPECT_NEAR(p[0], 0.85f * 0.95f - 0.1f, 1e-5);
  EXPECT_EQ(opt.steps(), 2);
}

TEST(Transformer, PositionalEncodingIsSinusoidal) {
  EXPECT_FLOAT_EQ(Transformer::Encoding(0, 0, 8), 0.f);
  EXPECT_FLOAT_EQ(Transformer::Encoding(0, 1, 8), 1.f);
  EXPECT_NEAR(Transformer::Encoding(3, 0, 8), std::sin(3.0), 1e-6);
  EXPECT_NEAR(Transformer::Encoding(3, 3, 8), std::cos(3.0 * std::pow(10000.0, -2.0 / 8)), 1e-6);
}

}  // namespace
}  // namespace fdb::nn
