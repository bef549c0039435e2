// H.264 MP4 (FFmpeg's muxer and libx264, which browsers play); the same frames give the same
// bytes whatever the number of threads or CPUs and whatever the heap held. The file is written under a temporary name and
// renamed into place by Close(), so a killed run never leaves a truncated video under the final
// name.
#pragma once

#include <memory>
#include <string>

#include "sim/render.h"

namespace fdb::sim {

class VideoWriter {
 public:
  // Throws fdb::Error naming the path when the encoder cannot be opened.
  VideoWriter(const std::string& path, int width, int height, double fps = 20.0);
  ~VideoWriter();  // without Close(), the temporary file is removed
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  // Appends a frame (must match the size); `caption` is drawn at the bottom when non-empty.
  void Write(const Image& frame, const std::string& caption = "");
  void Close();  // finishes the file and renames it into place
  int frames() const { return frames_; }

 private:
  void Discard();  // closes the encoder and removes the unpublished temporary file
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string path_, tmp_path_;
  int width_, height_, frames_ = 0;
  bool closed_ = false;
};

// "" when the file at `path` is a whole MP4 (top-level boxes that tile the file exactly, ftyp
// and moov among them), otherwise what is wrong. Close() publishes only whole files; a video
// cut short by a full disk that FFmpeg did not report is found this way.
std::string Mp4Problem(const std::string& path);

// Number of frames in a video file as decoded by OpenCV (for tests and `fdbench info`).
int CountVideoFrames(const std::string& path);

}  // namespace fdb::sim
