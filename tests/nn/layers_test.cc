// The image and element-wise layers (nn/conv.h, nn/layers.h): every parameter and input
// gradient against central finite differences (with proof that the check catches a wrong one),
// Conv2d against a direct convolution loop, known answers for the spatial softmax, LayerNorm
// and GELU, and Conv2d's bits on one and two threads.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <numbers>
#include <vector>

#include "core/random.h"
#include "nn/conv.h"
#include "nn/gradcheck.h"
#include "nn/layers.h"
#include "nn/threads.h"
#include "tests/nn/test_util.h"

namespace fdb::nn {
namespace {

using testutil::kTol;

Mat Random(int64_t r, int64_t c, uint64_t seed, float scale = 1.f) {
  return testutil::RandomMat(r, c, seed, scale, "layers-test");
}

double Dot(const Mat& y, const Mat& w) {
  double s = 0;
  for (int64_t i = 0; i < y.size(); ++i) s += double(y.data()[i]) * w.data()[i];
  return s;
}

std::vector<float> Flat(const Mat& m) { return std::vector<float>(m.data(), m.data() + m.size()); }

// A layer under test: y = f(params, x); the loss is <y, weights>, so dL/dy = weights.
struct Problem {
  std::function<Mat(const std::vector<float>& p, const Mat& x)> forward;
  std::vector<float> params;
  Mat x, weights;
  std::vector<float> dparams;  // the analytic gradients at (params, x)
  Mat dx;
};

double ParamError(const Problem& pr, const std::vector<float>& g) {
  auto loss = [&](const std::vector<float>& p) { return Dot(pr.forward(p, pr.x), pr.weights); };
  return CheckGradient(loss, pr.params, g, int(g.size())).rel_error;
}

double InputError(const Problem& pr, const std::vector<float>& dx) {
  auto loss = [&](const std::vector<float>& v) {
    return Dot(pr.forward(pr.params, CMapMat(v.data(), pr.x.rows(), pr.x.cols())), pr.weights);
  };
  return CheckGradient(loss, Flat(pr.x), dx, int(dx.size())).rel_error;
}

// Both gradients pass, and both checks reject a perturbed copy (a tenth of the coordinates
// scaled by 1.3 and one sign flipped).
void ExpectGradients(const Problem& pr, bool has_params = true) {
  auto corrupt = [](std::vector<float> g) {
    for (size_t i = 0; i < g.size(); i += 10) g[i] *= 1.3f;
    g.back() = -g.back() + 0.1f;
    return g;
  };
  if (has_params) {
    EXPECT_LT(ParamError(pr, pr.dparams), kTol);
    EXPECT_GT(ParamError(pr, corrupt(pr.dparams)), kTol);
  }
  const auto dx = Flat(pr.dx);
  EXPECT_LT(InputError(pr, dx), kTol);
  EXPECT_GT(InputError(pr, corrupt(dx)), kTol);
}

// Backward must add to the gradient buffer: it starts at 1 and 1 is taken off afterwards.
std::vector<float> Ones(const ParamLayout& l) { return std::vector<float>(size_t(l.size()), 1.f); }
void TakeOffOnes(std::vector<float>& g) {
  for (float& v : g) v -= 1.f;
}

// ---------------------------------------------------------------- Conv2d

struct ConvCase {
  ImageShape in;
  int out, k, s, p;
};

std::ostream& operator<<(std::ostream& os, const ConvCase& c) {
  return os << c.in.c << "x" << c.in.h << "x" << c.in.w << " -> " << c.out << " k" << c.k << " s" << c.s
            << " p" << c.p;
}

// stride 2 + padding 1 on a non-square image, the encoder's k5 s2 p2, no padding, and a
// stride of 3 (the generic strided path) with padding 2 wider than half the kernel
const ConvCase kConvCases[] = {
    {{2, 5, 7}, 3, 3, 2, 1}, {{2, 9, 8}, 2, 5, 2, 2}, {{3, 6, 6}, 2, 3, 1, 0}, {{1, 7, 4}, 2, 2, 3, 2},
};

// y[co, oy, ox] = b[co] + sum W[co, (ci k + ky) k + kx] x[ci, oy s - p + ky, ox s - p + kx]
Mat DirectConv(const ConvCase& c, const Conv2d& conv, const float* p, const Mat& x) {
  const ImageShape o = conv.out_shape();
  const auto w = View(p, conv.w());
  const auto b = ViewVec(p, conv.b());
  Mat y(o.size(), x.cols());
  for (int64_t n = 0; n < x.cols(); ++n)
    for (int co = 0; co < o.c; ++co)
      for (int oy = 0; oy < o.h; ++oy)
        for (int ox = 0; ox < o.w; ++ox) {
          double s = b[co];
          for (int ci = 0; ci < c.in.c; ++ci)
            for (int ky = 0; ky < c.k; ++ky)
              for (int kx = 0; kx < c.k; ++kx) {
                const int iy = oy * c.s - c.p + ky, ix = ox * c.s - c.p + kx;
                if (iy < 0 || iy >= c.in.h || ix < 0 || ix >= c.in.w) continue;
                s += double(w(co, (ci * c.k + ky) * c.k + kx)) * x((ci * c.in.h + iy) * c.in.w + ix, n);
              }
          y((co * o.h + oy) * o.w + ox, n) = float(s);
        }
  return y;
}

Problem ConvProblem(const ConvCase& c, int batch = 2) {
  auto conv = std::make_shared<Conv2d>(c.in, c.out, c.k, c.s, c.p);
  ParamLayout layout;
  conv->Register(layout, "conv");
  Problem pr;
  pr.params.assign(size_t(layout.size()), 0.f);
  core::Rng rng(11, "init");
  conv->Init(pr.params.data(), rng);
  pr.x = Random(c.in.size(), batch, 21);
  pr.weights = Random(conv->out_shape().size(), batch, 22);
  pr.forward = [conv](const std::vector<float>& p, const Mat& x) {
    Conv2d::Cache cache;
    Mat y;
    conv->Forward(p.data(), x, y, cache);
    return y;
  };
  Conv2d::Cache cache;
  Mat y;
  conv->Forward(pr.params.data(), pr.x, y, cache);
  pr.dparams = Ones(layout);
  conv->Backward(pr.params.data(), pr.x, pr.weights, cache, pr.dparams.data(), &pr.dx);
  TakeOffOnes(pr.dparams);
  return pr;
}

class ConvTest : public ::testing::TestWithParam<ConvCase> {};

TEST_P(ConvTest, OutputShapeFollowsTheFormula) {
  const ConvCase c = GetParam();
  const Conv2d conv(c.in, c.out, c.k, c.s, c.p);
  EXPECT_EQ(conv.out_shape(), (ImageShape{c.out, (c.in.h + 2 * c.p - c.k) / c.s + 1, (c.in.w + 2 * c.p - c.k) / c.s + 1}));
  EXPECT_EQ(conv.MacsPerImage(), double(conv.out_shape().size()) * c.in.c * c.k * c.k);
}

TEST_P(ConvTest, ForwardMatchesDirectConvolution) {
  const ConvCase c = GetParam();
  Conv2d conv(c.in, c.out, c.k, c.s, c.p);
  ParamLayout layout;
  conv.Register(layout, "conv");
  std::vector<float> p(size_t(layout.size()));
  core::Rng rng(4, "init");
  conv.Init(p.data(), rng);
  const Mat x = Random(c.in.size(), 3, 5);
  Conv2d::Cache cache;
  Mat y;
  conv.Forward(p.data(), x, y, cache);
  const Mat ref = DirectConv(c, conv, p.data(), x);
  ASSERT_EQ(y.rows(), ref.rows());
  ASSERT_EQ(y.cols(), 3);
  EXPECT_LT((y - ref).cwiseAbs().maxCoeff(), 1e-5f) << c;
}

// dW and dx against the adjoint of the direct loop: dW[co, j] = sum dy x[tap], dx[tap] += W dy
TEST_P(ConvTest, BackwardMatchesDirectAdjoint) {
  const ConvCase c = GetParam();
  Conv2d conv(c.in, c.out, c.k, c.s, c.p);
  ParamLayout layout;
  conv.Register(layout, "conv");
  std::vector<float> p(size_t(layout.size()));
  core::Rng rng(6, "init");
  conv.Init(p.data(), rng);
  const Mat x = Random(c.in.size(), 2, 7), dy = Random(conv.out_shape().size(), 2, 8);
  Conv2d::Cache cache;
  Mat y, dx;
  conv.Forward(p.data(), x, y, cache);
  std::vector<float> g(p.size(), 0.f);
  conv.Backward(p.data(), x, dy, cache, g.data(), &dx);
  const ImageShape o = conv.out_shape();
  const auto w = View(p.data(), conv.w());
  Eigen::MatrixXd dw = Eigen::MatrixXd::Zero(o.c, c.in.c * c.k * c.k), dxr = Eigen::MatrixXd::Zero(x.rows(), 2);
  Eigen::VectorXd db = Eigen::VectorXd::Zero(o.c);
  for (int n = 0; n < 2; ++n)
    for (int co = 0; co < o.c; ++co)
      for (int oy = 0; oy < o.h; ++oy)
        for (int ox = 0; ox < o.w; ++ox) {
          const double d = dy((co * o.h + oy) * o.w + ox, n);
          db[co] += d;
          for (int ci = 0; ci < c.in.c; ++ci)
            for (int ky = 0; ky < c.k; ++ky)
              for (int kx = 0; kx < c.k; ++kx) {
                const int iy = oy * c.s - c.p + ky, ix = ox * c.s - c.p + kx;
                if (iy < 0 || iy >= c.in.h || ix < 0 || ix >= c.in.w) continue;
                const int j = (ci * c.k + ky) * c.k + kx, i = (ci * c.in.h + iy) * c.in.w + ix;
                dw(co, j) += d * x(i, n);
                dxr(i, n) += d * w(co, j);
              }
        }
  EXPECT_LT((View(g.data(), conv.w()).cast<double>() - dw).cwiseAbs().maxCoeff(), 1e-4) << c;
  EXPECT_LT((ViewVec(g.data(), conv.b()).cast<double>() - db).cwiseAbs().maxCoeff(), 1e-4) << c;
  EXPECT_LT((dx.cast<double>() - dxr).cwiseAbs().maxCoeff(), 1e-4) << c;
}

TEST_P(ConvTest, GradientsMatchFiniteDifferences) { ExpectGradients(ConvProblem(GetParam())); }

INSTANTIATE_TEST_SUITE_P(Shapes, ConvTest, ::testing::ValuesIn(kConvCases));

TEST(Conv2d, InitIsUniformInTheFanInBound) {
  Conv2d conv({4, 8, 8}, 6, 3, 1, 1);
  ParamLayout layout;
  conv.Register(layout, "c");
  ASSERT_EQ(layout.slots().size(), 2u);
  EXPECT_EQ(layout.slots()[0].name, "c.w");
  EXPECT_EQ(layout.slots()[1].name, "c.b");
  EXPECT_EQ(conv.w().rows, 6);
  EXPECT_EQ(conv.w().cols, 36);
  std::vector<float> p(size_t(layout.size()), 0.f);
  core::Rng rng(1, "init");
  conv.Init(p.data(), rng);
  const float bound = 1.f / 6.f;  // 1 / sqrt(4 * 3 * 3)
  const auto w = ViewVec(p.data(), conv.w());
  EXPECT_LE(w.cwiseAbs().maxCoeff(), bound);
  EXPECT_GT(w.cwiseAbs().maxCoeff(), 0.9f * bound);
  EXPECT_LE(ViewVec(p.data(), conv.b()).cwiseAbs().maxCoeff(), bound);
  EXPECT_GT(ViewVec(p.data(), conv.b()).cwiseAbs().maxCoeff(), 0.f);
}

// Forward and backward on batches wide enough for the per-image loops to run on both threads
// (and, in the first, for nn::Gemm's own split of dW, depth 1024) give the same bits on one and
// two threads.
TEST(Conv2d, SameBitsOnOneAndTwoThreads) {
  struct Case {
    ConvCase c;
    int batch;
  };
  for (const auto& [c, batch] : {Case{{{16, 32, 32}, 64, 3, 1, 1}, 2}, Case{{{3, 32, 30}, 8, 5, 2, 2}, 32}}) {
    Conv2d conv(c.in, c.out, c.k, c.s, c.p);
    ParamLayout layout;
    conv.Register(layout, "conv");
    std::vector<float> p(size_t(layout.size()));
    core::Rng rng(2, "init");
    conv.Init(p.data(), rng);
    const Mat x = Random(c.in.size(), batch, 3), dy = Random(conv.out_shape().size(), batch, 4);
    Mat y[2], dx[2];
    std::vector<float> g[2];
    const int old = SetThreads(1);
    for (int t = 0; t < 2; ++t) {
      SetThreads(t + 1);
      Conv2d::Cache cache;
      conv.Forward(p.data(), x, y[t], cache);
      g[t].assign(p.size(), 0.f);
      conv.Backward(p.data(), x, dy, cache, g[t].data(), &dx[t]);
    }
    SetThreads(old);
    EXPECT_EQ(std::memcmp(y[0].data(), y[1].data(), size_t(y[0].size()) * sizeof(float)), 0) << c;
    EXPECT_EQ(std::memcmp(dx[0].data(), dx[1].data(), size_t(dx[0].size()) * sizeof(float)), 0) << c;
    EXPECT_EQ(g[0], g[1]) << c;
  }
}

// ---------------------------------------------------------------- pooling

TEST(GlobalAvgPool, MeansEachChannelAndGradientMatches) {
  const ImageShape in{3, 4, 5};
  Problem pr;
  pr.x = Random(in.size(), 2, 31);
  pr.weights = Random(in.c, 2, 32);
  pr.forward = [in](const std::vector<float>&, const Mat& x) {
    Mat y;
    GlobalAvgPool(in, x, y);
    return y;
  };
  const Mat y = pr.forward({}, pr.x);
  ASSERT_EQ(y.rows(), 3);
  EXPECT_NEAR(y(1, 1), pr.x.col(1).segment(20, 20).mean(), 1e-6);
  GlobalAvgPoolBackward(in, pr.weights, pr.dx);
  ExpectGradients(pr, /*has_params=*/false);
}

Problem SoftmaxProblem(ImageShape in, float log_temp) {
  auto ss = std::make_shared<SpatialSoftmax>(in);
  ParamLayout layout;
  ss->Register(layout, "ss");
  Problem pr;
  pr.params.assign(size_t(layout.size()), 0.f);
  ss->Init(pr.params.data());
  pr.params[size_t(layout.slots()[0].offset)] = log_temp;
  pr.x = Random(in.size(), 3, 41, 1.5f);
  pr.weights = Random(ss->out_dim(), 3, 42);
  pr.forward = [ss](const std::vector<float>& p, const Mat& x) {
    SpatialSoftmax::Cache cache;
    Mat y;
    ss->Forward(p.data(), x, y, cache);
    return y;
  };
  SpatialSoftmax::Cache cache;
  Mat y;
  ss->Forward(pr.params.data(), pr.x, y, cache);
  pr.dparams = Ones(layout);
  ss->Backward(pr.params.data(), pr.x, pr.weights, cache, pr.dparams.data(), &pr.dx);
  TakeOffOnes(pr.dparams);
  return pr;
}

TEST(SpatialSoftmax, GradientsMatchFiniteDifferences) {
  for (float log_temp : {0.f, 0.4f, -0.3f}) {
    const Problem pr = SoftmaxProblem({2, 4, 6}, log_temp);
    ASSERT_EQ(pr.dparams.size() >= 1, true);
    ExpectGradients(pr);
  }
}

// A one-hot map puts all the attention on its pixel: the keypoint is that pixel's coordinates,
// linspace(-1, 1, W)[x] and linspace(-1, 1, H)[y]; a flat map gives the centre.
TEST(SpatialSoftmax, OneHotMapGivesThatPixelsCoordinates) {
  const ImageShape in{3, 4, 6};
  SpatialSoftmax ss(in);
  EXPECT_EQ(ss.out_dim(), 6);
  ParamLayout layout;
  ss.Register(layout, "ss");
  EXPECT_EQ(layout.slots()[0].name, "ss.log_temperature");
  std::vector<float> p(size_t(layout.size()), 5.f);
  ss.Init(p.data());
  EXPECT_EQ(p[size_t(layout.slots()[0].offset)], 0.f);
  Mat x = Mat::Zero(in.size(), 2);
  x(0 * 24 + 2 * 6 + 5, 0) = 60.f;  // channel 0: y 2, x 5
  x(1 * 24 + 0 * 6 + 0, 0) = 60.f;  // channel 1: top left
  x(2 * 24 + 3 * 6 + 1, 0) = 60.f;  // channel 2: y 3, x 1
  x.col(1).setConstant(-2.f);       // flat maps
  SpatialSoftmax::Cache cache;
  Mat y;
  ss.Forward(p.data(), x, y, cache);
  ASSERT_EQ(y.rows(), 6);
  const float expected[6] = {1.f, -1.f + 4.f / 3.f, -1.f, -1.f, -1.f + 2.f / 5.f, 1.f};
  for (int r = 0; r < 6; ++r) {
    EXPECT_NEAR(y(r, 0), expected[r], 1e-5) << r;
    EXPECT_NEAR(y(r, 1), 0.f, 1e-6) << r;
  }
  EXPECT_NEAR(cache.softmax.col(0).sum(), 3.f, 1e-5);
}

// ---------------------------------------------------------------- activations

Problem Elementwise(std::function<void(const Mat&, Mat&)> f, std::function<void(const Mat&, const Mat&, Mat&)> df,
                    const Mat& x) {
  Problem pr;
  pr.x = x;
  pr.weights = Random(x.rows(), x.cols(), 52);
  pr.forward = [f](const std::vector<float>&, const Mat& in) {
    Mat y;
    f(in, y);
    return y;
  };
  df(pr.x, pr.weights, pr.dx);
  return pr;
}

TEST(Gelu, MatchesTheTanhFormulaAndItsGradient) {
  const Mat x = Random(7, 5, 51, 2.f);
  Mat y;
  Gelu(x, y);
  for (int64_t i = 0; i < x.size(); ++i) {
    const double v = x.data()[i];
    const double ref = 0.5 * v * (1 + std::tanh(std::sqrt(2 / std::numbers::pi) * (v + 0.044715 * v * v * v)));
    EXPECT_NEAR(y.data()[i], ref, 1e-6);
  }
  Mat one(1, 3);
  one << 0.f, 1.f, -1.f;
  Gelu(one, y);
  EXPECT_NEAR(y(0, 1), 0.841192f, 1e-6);
  EXPECT_NEAR(y(0, 2), -0.158808f, 1e-6);
  EXPECT_EQ(y(0, 0), 0.f);
  ExpectGradients(Elementwise(Gelu, GeluBackward, x), /*has_params=*/false);
}

TEST(Relu, ClampsAndGradientMatches) {
  Mat x = Random(6, 4, 61);
  for (int64_t i = 0; i < x.size(); ++i)  // away from the kink, so finite differences hold
    x.data()[i] += x.data()[i] >= 0 ? 0.1f : -0.1f;
  Mat y;
  Relu(x, y);
  EXPECT_EQ(y, x.cwiseMax(0.f));
  ExpectGradients(Elementwise(Relu, ReluBackward, x), /*has_params=*/false);
}

// ---------------------------------------------------------------- LayerNorm

TEST(LayerNorm, InitialisedItNormalisesEachColumn) {
  LayerNorm ln(10);
  ParamLayout layout;
  ln.Register(layout, "ln");
  EXPECT_EQ(layout.slots()[0].name, "ln.gamma");
  EXPECT_EQ(layout.slots()[1].name, "ln.beta");
  std::vector<float> p(size_t(layout.size()), 3.f);
  ln.Init(p.data());
  Mat x = Random(10, 6, 71, 4.f);
  x.array() += 7.f;
  LayerNorm::Cache cache;
  Mat y;
  ln.Forward(p.data(), x, y, cache);
  for (int b = 0; b < 6; ++b) {
    const double mean = y.col(b).cast<double>().mean();
    const double var = (y.col(b).cast<double>().array() - mean).square().mean();  // biased
    EXPECT_NEAR(mean, 0, 1e-6) << b;
    EXPECT_NEAR(var, 1, 1e-4) << b;
  }
}

TEST(LayerNorm, GradientsMatchFiniteDifferences) {
  auto ln = std::make_shared<LayerNorm>(6);
  ParamLayout layout;
  ln->Register(layout, "ln");
  Problem pr;
  pr.params.assign(size_t(layout.size()), 0.f);
  ln->Init(pr.params.data());
  core::Rng rng(81, "perturb");  // gamma and beta away from 1 and 0
  for (float& v : pr.params) v += float(rng.Uniform(-0.5, 0.5));
  pr.x = Random(6, 4, 82, 2.f);
  pr.weights = Random(6, 4, 83);
  pr.forward = [ln](const std::vector<float>& p, const Mat& x) {
    LayerNorm::Cache cache;
    Mat y;
    ln->Forward(p.data(), x, y, cache);
    return y;
  };
  LayerNorm::Cache cache;
  Mat y;
  ln->Forward(pr.params.data(), pr.x, y, cache);
  pr.dparams = Ones(layout);
  ln->Backward(pr.params.data(), pr.weights, cache, pr.dparams.data(), &pr.dx);
  TakeOffOnes(pr.dparams);
  ExpectGradients(pr);
}

// ---------------------------------------------------------------- Embedding

TEST(Embedding, LooksUpColumnsAndGradientsAddPerId) {
  auto emb = std::make_shared<Embedding>(5, 3);
  ParamLayout layout;
  emb->Register(layout, "tok");
  EXPECT_EQ(layout.slots()[0].name, "tok.table");
  EXPECT_EQ(emb->table().rows, 3);
  EXPECT_EQ(emb->table().cols, 5);
  std::vector<float> p(size_t(layout.size()));
  core::Rng rng(91, "init");
  emb->Init(p.data(), rng);
  const std::vector<int32_t> ids{4, 0, 4, 2, 4};  // repeats: their gradients add
  Mat y;
  emb->Forward(p.data(), ids, y);
  ASSERT_EQ(y.cols(), 5);
  EXPECT_EQ(y.col(3), View(p.data(), emb->table()).col(2));
  const Mat w = Random(3, 5, 92);
  std::vector<float> g = Ones(layout);
  emb->Backward(ids, w, g.data());
  TakeOffOnes(g);
  auto loss = [&](const std::vector<float>& pp) {
    Mat yy;
    emb->Forward(pp.data(), ids, yy);
    return Dot(yy, w);
  };
  EXPECT_LT(CheckGradient(loss, p, g, int(g.size())).rel_error, kTol);
  auto bad = g;
  bad[size_t(emb->table().offset + 4 * 3)] *= 0.5f;  // a repeated id counted once less
  EXPECT_GT(CheckGradient(loss, p, bad, int(bad.size())).rel_error, kTol);
}

TEST(Embedding, InitIsStandardNormal) {
  Embedding emb(64, 32);
  ParamLayout layout;
  emb.Register(layout, "e");
  std::vector<float> p(size_t(layout.size()));
  core::Rng rng(93, "init");
  emb.Init(p.data(), rng);
  const auto t = ViewVec(p.data(), emb.table());
  const double mean = t.cast<double>().mean();
  const double var = (t.cast<double>().array() - mean).square().mean();
  EXPECT_NEAR(mean, 0, 0.06);
  EXPECT_NEAR(var, 1, 0.08);
}

TEST(Embedding, IdOutsideTheVocabularyAborts) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");  // earlier tests' GEMMs started OpenMP threads
  Embedding emb(5, 3);
  ParamLayout layout;
  emb.Register(layout, "e");
  std::vector<float> p(size_t(layout.size()), 0.f);
  Mat y;
  EXPECT_DEATH_IF_SUPPORTED(emb.Forward(p.data(), {5}, y), "");
  EXPECT_DEATH_IF_SUPPORTED(emb.Forward(p.data(), {-1}, y), "");
}

}  // namespace
}  // namespace fdb::nn
