#include "sim/video.h"

#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "core/error.h"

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
  const int fourcc = cv::VideoWriter::fourcc('a', 'v', 'c', '1');
  if (!impl_->writer.open(tmp_path_, cv::CAP_FFMPEG, fourcc, fps, cv::Size(width, height))) {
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

void VideoWriter::Close() {
  if (closed_) return;
  impl_->writer.release();
  closed_ = true;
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
