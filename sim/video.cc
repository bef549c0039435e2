#include "sim/video.h"

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

#include <sched.h>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "core/error.h"
#include "core/files.h"

namespace fdb::sim {

struct VideoWriter::Impl {
  cv::VideoWriter writer;
  cv::Mat bgr;
};

VideoWriter::VideoWriter(const std::string& path, int width, int height, double fps)
    : impl_(std::make_unique<Impl>()), path_(path), width_(width), height_(height) {
  std::filesystem::path p(path);
  if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path());
  // keep the .mp4 ending so that FFmpeg picks the MP4 container
  tmp_path_ = (p.parent_path() / (".tmp_" + p.filename().string())).string();
  // x264 picks its thread count when the writer opens, from the CPUs the opening thread may run
  // on (1.5 per CPU), and frame threads change the bitstream: left alone, the same frames give
  // other MP4 bytes on a machine with more cores, or under mpirun, which binds each rank to one
  // core. OpenCV 4.6 offers no thread option for its FFmpeg writer, so the opening thread is
  // held to one CPU while it opens: x264 runs single-threaded in the caller, the same bytes
  // everywhere (encoding is a small part of a rendered step), and the thread's CPUs come back.
  struct OneCpu {  // restores the thread's CPUs however the open ends
    cpu_set_t saved;
    bool pinned = false;
    OneCpu() {
      if (sched_getaffinity(0, sizeof(saved), &saved) != 0) return;
      int cpu = sched_getcpu();
      if (cpu < 0 || !CPU_ISSET(cpu, &saved))
        for (cpu = 0; cpu < CPU_SETSIZE - 1 && !CPU_ISSET(cpu, &saved); ++cpu) {
        }
      cpu_set_t one;
      CPU_ZERO(&one);
      CPU_SET(cpu, &one);
      pinned = sched_setaffinity(0, sizeof(one), &one) == 0;
    }
    ~OneCpu() {
      if (pinned) sched_setaffinity(0, sizeof(saved), &saved);
    }
  };
  bool opened = false;
  {
    const OneCpu hold;
    const int fourcc = cv::VideoWriter::fourcc('a', 'v', 'c', '1');
    opened = impl_->writer.open(tmp_path_, cv::CAP_FFMPEG, fourcc, fps, cv::Size(width, height));
  }
  if (!opened) {
    throw Error("cannot open an H.264 (avc1) video writer for " + path);
  }
}

VideoWriter::~VideoWriter() {
  if (!closed_) {
    impl_->writer.release();
    std::error_code ec;
    std::filesystem::remove(tmp_path_, ec);
  }
}

void VideoWriter::Write(const Image& frame, const std::string& caption) {
  FDB_CHECK(!closed_);
  FDB_CHECK(frame.width == width_ && frame.height == height_);
  cv::Mat rgb(height_, width_, CV_8UC3, const_cast<uint8_t*>(frame.rgb.data()));
  cv::cvtColor(rgb, impl_->bgr, cv::COLOR_RGB2BGR);
  if (!caption.empty()) {
    const double scale = 0.35 * width_ / 256.0;
    cv::rectangle(impl_->bgr, cv::Point(0, height_ - 16 * width_ / 256), cv::Point(width_, height_),
                  cv::Scalar(0, 0, 0), cv::FILLED);
    cv::putText(impl_->bgr, caption, cv::Point(3, height_ - 4 * width_ / 256),
                cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  }
  impl_->writer.write(impl_->bgr);
  ++frames_;
}

// FFmpeg writes moov last, so a write cut short by a full disk lacks it
std::string Mp4Problem(const std::string& path) {
  std::error_code ec;
  const uint64_t size = std::filesystem::file_size(path, ec);
  if (ec) return "cannot be read: " + ec.message();
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return "cannot be opened";
  bool ftyp = false, moov = false;
  uint64_t at = 0;
  std::string problem;
  while (at < size) {
    unsigned char h[16];
    if (std::fseek(f, long(at), SEEK_SET) != 0 || std::fread(h, 1, 8, f) != 8) {
      problem = "a box header cut short at byte " + std::to_string(at);
      break;
    }
    uint64_t len = (uint64_t(h[0]) << 24) | (uint64_t(h[1]) << 16) | (uint64_t(h[2]) << 8) | h[3];
    const std::string type(reinterpret_cast<const char*>(h + 4), 4);
    if (len == 1) {  // 64-bit size
      if (std::fread(h + 8, 1, 8, f) != 8) {
        problem = "a box header cut short at byte " + std::to_string(at);
        break;
      }
      len = 0;
      for (int i = 8; i < 16; ++i) len = (len << 8) | h[i];
    } else if (len == 0) {
      len = size - at;  // to the end of the file
    }
    if (len < 8 || at + len > size) {
      problem = "box '" + type + "' at byte " + std::to_string(at) + " runs past the end of the file";
      break;
    }
    ftyp |= type == "ftyp";
    moov |= type == "moov";
    at += len;
  }
  std::fclose(f);
  if (problem.empty() && !(ftyp && moov)) problem = ftyp ? "no moov box" : "no ftyp box";
  return problem;
}

void VideoWriter::Close() {
  if (closed_) return;
  impl_->writer.release();
  closed_ = true;
  // OpenCV reports no write errors: a video cut short (a full disk) is found here, and not
  // published
  const std::string problem = Mp4Problem(tmp_path_);
  if (!problem.empty()) {
    std::error_code ec;
    const uint64_t bytes = std::filesystem::file_size(tmp_path_, ec);
    std::filesystem::remove(tmp_path_, ec);
    const std::string free = core::FreeSpaceNote(path_);
    throw Error(path_ + ": the video was not written completely (" + problem + "; " + std::to_string(bytes) +
                " bytes written" + (free.empty() ? "" : ", " + free) + ")");
  }
  std::filesystem::rename(tmp_path_, path_);
}

int CountVideoFrames(const std::string& path) {
  if (!std::filesystem::exists(path)) throw Error("video not found: " + path);
  cv::VideoCapture cap(path, cv::CAP_FFMPEG);
  if (!cap.isOpened()) throw Error("cannot decode video " + path);
  int n = 0;
  cv::Mat frame;
  while (cap.read(frame)) ++n;
  return n;
}

}  // namespace fdb::sim
