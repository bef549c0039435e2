// The interface of a sequence backbone (LSTM, GRU, causal Transformer, per-step MLP).
//
// Batch layout: a batch of B sequences padded to T steps is a [D, T * B] column-major matrix
// whose column t * B + b is step t of sequence b (time-major), so the columns of one step are
// contiguous and the input projection of all steps is one GEMM. Every backbone is causal, so
// padding after a sequence's end never changes its valid outputs; masking is done by the loss,
// which puts zero gradient on padded columns (and inputs there should be zero).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/random.h"
#include "nn/params.h"

namespace fdb::nn {

// Activations a backbone keeps between Forward and Backward; reused across calls so that a
// training loop stops allocating after the first step.
struct SeqCache {
  static constexpr size_t kSlots = 24;  // the last one is SequenceModel's gathered batch
  std::vector<Mat> m = std::vector<Mat>(kSlots);  // fixed size: references stay valid
  int64_t cols = 0;  // batch columns (T * B) the activations describe; matrices may be wider
  Mat& at(size_t i) { return m.at(i); }
};

// Streaming state for one sequence, allocated once by NewStream (capacity = the longest
// sequence for backbones whose step cost grows with t, the Transformer).
struct StreamState {
  std::vector<Vec> v;
  Mat k, val;  // key / value cache (Transformer)
  int t = 0;
  int capacity = 0;
  void Reset() {
    for (auto& x : v) x.setZero();
    t = 0;
  }
};

class SequenceModel {
 public:
  virtual ~SequenceModel() = default;
  virtual std::string Kind() const = 0;
  virtual int in_dim() const = 0;
  virtual int out_dim() const = 0;
  // Records this model's blocks in `layout` (once, before any other call).
  virtual void Register(ParamLayout& layout) = 0;
  virtual void Init(float* params, core::Rng& rng) const = 0;
  // y = [out_dim, T * B].
  virtual void Forward(const float* params, const Mat& x, int T, int B, Mat& y,
                       SeqCache& cache) const = 0;
  // Accumulates dL/dparams into `grad` (+=) given dy = dL/dy; writes dL/dx into dx when given.
  // Must follow the Forward call that filled `cache` with the same x.
  virtual void Backward(const float* params, const Mat& x, const Mat& dy, int T, int B,
                        SeqCache& cache, float* grad, Mat* dx) const = 0;
  // A batch whose columns repeat a smaller set of distinct inputs (sliding causal contexts
  // share windows): column c of the [D, T * B] batch is x.col(gather[c]), or a zero input where
  // gather[c] < 0. Same outputs and gradients as Forward / Backward on that batch (no dx). The
  // default materialises the batch; the LSTM and GRU project each distinct input once and sum
  // the gradients of its copies before the weight GEMM, so their input-side cost no longer
  // grows with T.
  virtual void ForwardGathered(const float* params, const Mat& x, const std::vector<int64_t>& gather,
                               int T, int B, Mat& y, SeqCache& cache) const;
  virtual void BackwardGathered(const float* params, const Mat& x, const std::vector<int64_t>& gather,
                                const Mat& dy, int T, int B, SeqCache& cache, float* grad) const;
  // Restricts the activations of the last Forward / ForwardGathered of a T x B batch to the
  // sequences `keep` (increasing indices in [0, B)), in place, so that Backward /
  // BackwardGathered can then run with B' = keep.size() on the batch restricted the same way
  // (its columns t * B + keep[j], in that order; KeepColumns narrows dy in place, and the
  // backward reads its first T * B' columns). For losses whose gradient reaches few
  // sequences: the others contribute exact zeros, so skipping them changes no gradient.
  // Returns false where a backbone cannot (the default); the caller then runs the whole batch.
  virtual bool KeepSequences(const std::vector<int>& keep, int T, int B, SeqCache& cache) const;
  // Streaming: one step of one sequence, no allocation after NewStream.
  virtual StreamState NewStream(int capacity) const = 0;
  virtual void Step(const float* params, const float* x, StreamState& state, float* y) const = 0;
  // Multiply-adds per step per sequence, for FLOP accounting in benchmarks (forward only).
  virtual double ForwardMacsPerStep(int T) const = 0;
};

// A recurrent backbone whose input enters only through one projection Wx x per step (LSTM,
// GRU). Forward / Backward and their gathered forms are written once here around the
// subclass's recurrence: Forward puts Wx x of every column in cache slot kPre (the gathered
// form projects each distinct input once and gathers), Recur runs the recurrence from there;
// BackRecur leaves dL/d(Wx x) in slot DPreSlot(), from which dWx is one GEMM (the gathered form
// first sums the copies of each distinct input).
class ProjectedRecurrence : public SequenceModel {
 public:
  void Forward(const float* params, const Mat& x, int T, int B, Mat& y, SeqCache& cache) const final;
  void Backward(const float* params, const Mat& x, const Mat& dy, int T, int B, SeqCache& cache,
                float* grad, Mat* dx) const final;
  void ForwardGathered(const float* params, const Mat& x, const std::vector<int64_t>& gather, int T,
                       int B, Mat& y, SeqCache& cache) const final;
  void BackwardGathered(const float* params, const Mat& x, const std::vector<int64_t>& gather,
                        const Mat& dy, int T, int B, SeqCache& cache, float* grad) const final;
  bool KeepSequences(const std::vector<int>& keep, int T, int B, SeqCache& cache) const final;

 protected:
  static constexpr size_t kPre = 0, kProj = 20, kAcc = 21;  // cache slots used here
  // Recur and BackRecur read cache.cols (= T * B) columns of their slots, which may be wider
  // (KeepSequences narrows a batch in place without reallocating).
  virtual void Recur(const float* params, int T, int B, Mat& y, SeqCache& cache) const = 0;
  virtual void BackRecur(const float* params, const Mat& dy, int T, int B, SeqCache& cache,
                         float* grad) const = 0;
  virtual size_t DPreSlot() const = 0;
  // The slots holding one column per batch column that BackRecur reads (KeepSequences narrows them).
  virtual std::vector<size_t> ColumnSlots() const = 0;
  Slot wx_;  // the input projection [gates * H, D], registered by the subclass
};

// The gather of ForwardGathered: out = [x.rows(), gather.size()], zero columns for gather < 0.
void GatherColumns(const Mat& x, const std::vector<int64_t>& gather, Mat& out);
// Its adjoint: acc = [rows, n] zeroed, then acc.col(gather[c]) += d.col(c) for the first
// gather.size() columns of d (deterministic for any thread count: threads split the rows).
void ScatterAddColumns(const Mat& d, const std::vector<int64_t>& gather, int64_t n, Mat& acc);

// In place: column t * keep.size() + j of a time-major [rows, >= T * B] matrix becomes its
// column t * B + keep[j] (keep increasing in [0, B)); columns past T * keep.size() are left as
// they were. Threads split the rows.
void KeepColumns(Mat& m, const std::vector<int>& keep, int T, int B);

// "lstm", "gru", "transformer", "mlp"; throws fdb::Error on unknown kinds.
std::unique_ptr<SequenceModel> MakeSequenceModel(const std::string& kind, int in_dim, int hidden);

}  // namespace fdb::nn
