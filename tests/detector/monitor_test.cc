// The streaming Monitor reproduces offline scores and allocates nothing after construction
// (counted through a replaced global operator new and malloc in this test binary).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <new>

#include "core/error.h"
#include "detector/metrics.h"
#include "detector/monitor.h"
#include "test_util.h"

// ---- allocation counting ----------------------------------------------------------------------
// AddressSanitizer owns malloc and operator new: replacing them under FDB_SANITIZE would hand
// ASan memory it did not allocate, so that build compares scores but cannot count
// allocations (and says so by skipping).
#if defined(__SANITIZE_ADDRESS__)
#define FDB_COUNT_ALLOCATIONS 0
#else
#define FDB_COUNT_ALLOCATIONS 1
#endif
namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocs{0};
}  // namespace
#if FDB_COUNT_ALLOCATIONS
extern "C" void* __libc_malloc(size_t);
extern "C" void* __libc_calloc(size_t, size_t);
extern "C" void* __libc_realloc(void*, size_t);
extern "C" void* __libc_memalign(size_t, size_t);
// Eigen's aligned allocations go through malloc, so malloc is counted too
extern "C" void* malloc(size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) ++g_allocs;
  return __libc_malloc(n);
}
extern "C" void* calloc(size_t n, size_t s) {
  if (g_counting.load(std::memory_order_relaxed)) ++g_allocs;
  return __libc_calloc(n, s);
}
extern "C" void* realloc(void* p, size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) ++g_allocs;
  return __libc_realloc(p, n);
}
// the replaced operator new allocates with malloc, so free is the matching release; GCC 12
// cannot see through the replacement and warns on every delete below
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) ++g_allocs;
  if (void* p = __libc_malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, size_t) noexcept { std::free(p); }
void operator delete[](void* p, size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop
#endif  // FDB_COUNT_ALLOCATIONS

namespace fdb::detector {
namespace {

using testing::Ptrs;
using testing::TinyConfig;
using testing::TinyData;

struct Arch {
  std::string backbone;
  int context;
};
class MonitorTest : public ::testing::TestWithParam<Arch> {};

TEST_P(MonitorTest, MatchesOfflineScoresWithoutAllocating) {
  const auto data = TinyData();
  HideAndSeek det(TinyConfig(GetParam().backbone, GetParam().context));
  det.Fit(Ptrs(data), {});
  std::vector<std::vector<float>> calib;
  // calibrate on episodes the monitor does not replay: a calibration curve can touch the band
  // exactly, and then float rounding decides the alarm
  for (size_t i = 3; i < data.size(); ++i)
    if (data[i].success) calib.push_back(det.Score(data[i]));
  const Band band = FitFunctionalBand(calib, 0.5);
  Monitor mon(det, band);
  for (int ei = 0; ei < 3; ++ei) {
    const core::Episode& e = data[size_t(ei)];
    const auto offline = det.Score(e);
    std::vector<float> online;
    online.reserve(offline.size() + 1);
    int first = -1;
    mon.Reset();
    g_allocs = 0;
    g_counting = true;
    for (int t = 0; t < e.length; ++t) {
      const MonitorOutput o = mon.Step({e.embeddings.row(t).data(), size_t(e.embeddings.cols())});
      if (o.updated) {
        online.push_back(o.score);
        if (o.alarm && first < 0) first = o.window_index;
        EXPECT_FLOAT_EQ(o.threshold, float(band.upper(size_t(o.window_index))));
      }
    }
    const MonitorOutput fin = mon.Finish();
    if (fin.updated) {
      online.push_back(fin.score);
      if (fin.alarm && first < 0) first = fin.window_index;
    }
    g_counting = false;
    EXPECT_EQ(g_allocs.load(), 0) << "allocations during Step";
    ASSERT_EQ(online.size(), offline.size());
    for (size_t k = 0; k < online.size(); ++k) EXPECT_NEAR(online[k], offline[k], 2e-5) << k;
    EXPECT_EQ(first, FirstAlarm(offline, band));
    EXPECT_EQ(mon.first_alarm_window(), first);
  }
#if !FDB_COUNT_ALLOCATIONS
  GTEST_SKIP() << "scores checked; allocation counting is off under AddressSanitizer";
#endif
}

INSTANTIATE_TEST_SUITE_P(Backbones, MonitorTest,
                         ::testing::Values(Arch{"lstm", 0}, Arch{"lstm", 4}, Arch{"gru", 0},
                                           Arch{"transformer", 0}, Arch{"mlp", 1}),
                         [](const auto& info) {
                           return info.param.backbone + "_ctx" + std::to_string(info.param.context);
                         });

TEST(Monitor, LoadsSavedDetectorAndRejectsBadInput) {
  const auto data = TinyData();
  HideAndSeek det(TinyConfig());
  det.Fit(Ptrs(data), {});
  const auto path = (std::filesystem::temp_directory_path() / "fdb_monitor_test.fdbdet").string();
  det.Save(path);  // no band
  EXPECT_THROW(Monitor::Load(path), Error);
  det.Save(path, FixedBand(0.5f));
  Monitor mon = Monitor::Load(path);
  EXPECT_EQ(mon.input_dim(), 6);
  std::vector<float> x(6, 0.1f);
  EXPECT_NO_THROW(mon.Step(x));
  std::vector<float> wrong(5, 0.1f);
  EXPECT_THROW(mon.Step(wrong), Error);
  x[2] = NAN;
  EXPECT_THROW(mon.Step(x), Error);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace fdb::detector
