// Loads a saved detector (or, without an argument, trains a small one on synthetic data and
// saves it), then steps the Monitor through one episode as a control loop would.
#include <cstdio>
#include <exception>
#include <string>

#include "detector/hide_and_seek.h"
#include "detector/monitor.h"
#include "detector/synthetic.h"

int main(int argc, char** argv) {
  using namespace fdb::detector;
  try {
    SyntheticOptions so;
    so.episodes = 40;
    so.dim = 8;
    so.min_steps = so.max_steps = 40;
    auto episodes = MakeSyntheticEpisodes(so);
    std::string path = argc > 1 ? argv[1] : "example.fdbdet";
    if (argc <= 1) {
      HnsConfig c;
      c.hidden = 16, c.epochs = 20, c.warmup_epochs = 5, c.batch_size = 16, c.context = 0;
      HideAndSeek det(c);
      std::vector<const fdb::core::Episode*> train;
      for (int i = 0; i < 30; ++i) train.push_back(&episodes[size_t(i)]);
      det.Fit(train, {});
      std::vector<std::vector<float>> calib;
      for (int i = 30; i < 40; ++i)
        if (episodes[size_t(i)].success) calib.push_back(det.Score(episodes[size_t(i)]));
      BandOptions bo;
      bo.small = SmallCalibration::kNeverAlarm;
      det.Save(path, FitFunctionalBand(calib, 0.5, bo));
    }
    Monitor monitor = Monitor::Load(path);
    const auto& e = episodes[0];
    for (int t = 0; t < e.length; ++t) {
      const MonitorOutput o = monitor.Step({e.embeddings.row(t).data(), size_t(e.embeddings.cols())});
      if (o.updated)
        std::printf("window %2d  score %.3f  threshold %.3f%s\n", o.window_index, o.score,
                    o.threshold, o.alarm ? "  ALARM" : "");
    }
    std::printf("episode %s; monitor %s\n", e.success ? "succeeded" : "failed",
                monitor.alarmed() ? "raised an alarm" : "stayed quiet");
    return 0;
  } catch (const std::exception& ex) {
    std::fprintf(stderr, "monitor_example: %s\n", ex.what());
    return 1;
  }
}
