// Image layers over batches of columns: an image batch is a Mat [C*H*W, B], each column one
// image in CHW order (index c*H*W + y*W + x). Conv2d runs as im2col + nn::Gemm; pooling maps
// [C*H*W, B] to per-channel features. Every layer is a forward / backward pair whose backward
// accumulates (+=) into the caller's flat gradient buffer (STYLE.md 6, 13).
#pragma once

#include <cstdint>
#include <string>

#include "core/random.h"
#include "nn/params.h"

namespace fdb::nn {

struct ImageShape {
  int c = 0, h = 0, w = 0;
  int64_t size() const { return int64_t(c) * h * w; }
  bool operator==(const ImageShape&) const = default;
};

// y = conv(x, W) + b with a square kernel, zero padding and a stride; W is [out, c*k*k] with
// column index (ci*k + ky)*k + kx, b is [out, 1].
class Conv2d {
 public:
  Conv2d(ImageShape in, int out_channels, int kernel, int stride = 1, int padding = 0);
  ImageShape in_shape() const { return in_; }
  ImageShape out_shape() const { return out_; }
  int kernel() const { return k_; }
  int stride() const { return stride_; }
  int padding() const { return pad_; }
  void Register(ParamLayout& layout, const std::string& name);  // "<name>.w", "<name>.b"
  void Init(float* p, core::Rng& rng) const;  // U(-1/sqrt(fan_in), +), as PyTorch's Conv2d
  struct Cache {
    Mat cols;     // im2col of the last Forward's input
    Mat scratch;  // backward workspace
  };
  // x [in.size(), B] -> y [out.size(), B] (resized).
  void Forward(const float* p, const Mat& x, Mat& y, Cache& cache) const;
  // dy [out.size(), B]; needs the cache of the Forward on the same x. grad += dL/dW, dL/db;
  // *dx = dL/dx when dx is not null.
  void Backward(const float* p, const Mat& x, const Mat& dy, Cache& cache, float* grad,
                Mat* dx) const;
  double MacsPerImage() const { return double(out_.size()) * in_.c * k_ * k_; }
  const Slot& w() const { return w_; }
  const Slot& b() const { return b_; }

 private:
  ImageShape in_, out_;
  int k_, stride_, pad_;
  Slot w_, b_;
};

// [C*H*W, B] -> [C, B]: the mean of each channel.
void GlobalAvgPool(ImageShape in, const Mat& x, Mat& y);
void GlobalAvgPoolBackward(ImageShape in, const Mat& dy, Mat& dx);  // dx [in.size(), B]

// robomimic's spatial softmax (keypoint pooling): per channel, a softmax over the H*W
// positions of x / temperature, and the expected image coordinates under it, each in [-1, 1]
// (x from left to right, y from top to bottom). [C*H*W, B] -> [2C, B], rows (x_0, y_0, x_1,
// y_1, ...). The temperature is one learned parameter (stored as its log, initialised to 0).
class SpatialSoftmax {
 public:
  explicit SpatialSoftmax(ImageShape in);
  int out_dim() const { return 2 * in_.c; }
  ImageShape in_shape() const { return in_; }
  void Register(ParamLayout& layout, const std::string& name);  // "<name>.log_temperature"
  void Init(float* p) const;
  struct Cache {
    Mat softmax;  // [C*H*W, B] attention of the last Forward
  };
  void Forward(const float* p, const Mat& x, Mat& y, Cache& cache) const;
  void Backward(const float* p, const Mat& x, const Mat& dy, Cache& cache, float* grad,
                Mat* dx) const;

 private:
  ImageShape in_;
  Slot log_temp_;
};

}  // namespace fdb::nn
