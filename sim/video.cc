#include "sim/video.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <string>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/error.h>
#include <libavutil/frame.h>
#include <libavutil/log.h>
}

#include "core/error.h"
#include "core/files.h"

namespace fdb::sim {

namespace {

std::string AvError(int code) {
  char buf[AV_ERROR_MAX_STRING_SIZE] = {0};
  av_strerror(code, buf, sizeof(buf));
  return buf;
}

// x264's instruction sets up to AVX2: its AVX-512 code reads memory it has not written, so the
// same frames gave other bytes depending on what the heap held before (glibc's MALLOC_PERTURB_
// chose among them; the ffmpeg command shows it too). Up to AVX2 the bytes are those of an
// AVX-512 run on fresh memory, and the same on every level from SSSE3 up (measured on ffmpeg's
// testsrc2; SSE2 alone gives x264's C code's bytes, which differ). Only sets this CPU has are
// named: x264 takes the list as given.
std::string X264Instructions() {
#if defined(__x86_64__)
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") && __builtin_cpu_supports("bmi2"))
    return "asm=AVX2";
  if (__builtin_cpu_supports("avx")) return "asm=AVX";
  if (__builtin_cpu_supports("sse4.2")) return "asm=SSE4.2";
  if (__builtin_cpu_supports("ssse3")) return "asm=SSSE3";
  return "asm=SSE2";
#else
  return "";
#endif
}

}  // namespace

// libavformat's MP4 muxer and libx264 driven directly rather than through OpenCV's writer, so
// that every setting that changes the bytes is fixed here: one encoder thread (left to itself,
// x264 picks its thread count from the CPUs, and frame threads change the bitstream), x264's
// instruction sets up to AVX2 (X264Instructions), no version strings (bitexact), and the
// RGB -> YUV 4:2:0 conversion done below in integers over exactly the frame's pixels.
struct VideoWriter::Impl {
  AVFormatContext* format = nullptr;
  AVCodecContext* codec = nullptr;
  AVStream* stream = nullptr;
  AVFrame* frame = nullptr;
  AVPacket* packet = nullptr;
  cv::Mat rgb;  // the frame with its caption

  ~Impl() {
    av_packet_free(&packet);
    av_frame_free(&frame);
    avcodec_free_context(&codec);
    if (format) {
      if (format->pb) avio_closep(&format->pb);
      avformat_free_context(format);
    }
  }

  // Sends `f` (nullptr: flush) and writes every packet the encoder hands back.
  void Encode(const AVFrame* f, const std::string& path) {
    int ret = avcodec_send_frame(codec, f);
    if (ret < 0) throw Error(path + ": the H.264 encoder refused a frame (" + AvError(ret) + ")");
    for (;;) {
      ret = avcodec_receive_packet(codec, packet);
      if (ret == AVERROR(EAGAIN) || ret == AVERROR_EOF) return;
      if (ret < 0) throw Error(path + ": the H.264 encoder failed (" + AvError(ret) + ")");
      av_packet_rescale_ts(packet, codec->time_base, stream->time_base);
      packet->stream_index = stream->index;
      ret = av_interleaved_write_frame(format, packet);  // takes the packet's data
      if (ret < 0) throw Error(path + ": cannot write the video (" + AvError(ret) + ")");
    }
  }
};

VideoWriter::VideoWriter(const std::string& path, int width, int height, double fps)
    : impl_(std::make_unique<Impl>()), path_(path), width_(width), height_(height) {
  if (width <= 0 || height <= 0 || width % 2 != 0 || height % 2 != 0)
    throw Error(path + ": an H.264 video needs an even frame size, not " + std::to_string(width) + "x" +
                std::to_string(height));
  if (!(fps > 0) || !std::isfinite(fps)) throw Error(path + ": the video's frame rate must be positive");
  std::filesystem::path p(path);
  if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path());
  tmp_path_ = (p.parent_path() / (".tmp_" + p.filename().string())).string();
  static std::once_flag quiet;  // FFmpeg's and x264's statistics would go to stderr
  std::call_once(quiet, [] { av_log_set_level(AV_LOG_ERROR); });
  Impl& v = *impl_;
  auto fail = [&](const std::string& what, int code) {
    Discard();  // nothing partial is left
    throw Error("cannot open an H.264 video writer for " + path + ": " + what +
                (code < 0 ? " (" + AvError(code) + ")" : std::string()));
  };
  int ret = avformat_alloc_output_context2(&v.format, nullptr, "mp4", tmp_path_.c_str());
  if (ret < 0 || !v.format) fail("no MP4 muxer", ret);
  v.format->flags |= AVFMT_FLAG_BITEXACT;
  const AVCodec* h264 = avcodec_find_encoder_by_name("libx264");
  if (!h264) fail("FFmpeg was built without libx264", 0);
  v.stream = avformat_new_stream(v.format, nullptr);
  v.codec = avcodec_alloc_context3(h264);
  v.frame = av_frame_alloc();
  v.packet = av_packet_alloc();
  if (!v.stream || !v.codec || !v.frame || !v.packet) fail("out of memory", 0);
  const AVRational rate = av_d2q(fps, 100000);
  v.codec->width = width;
  v.codec->height = height;
  v.codec->pix_fmt = AV_PIX_FMT_YUV420P;
  v.codec->time_base = av_inv_q(rate);
  v.codec->framerate = rate;
  v.codec->gop_size = 12 * std::max(1, int(std::lround(fps)));  // a key frame every 12 s
  v.codec->thread_count = 1;
  v.codec->flags |= AV_CODEC_FLAG_BITEXACT;
  if (v.format->oformat->flags & AVFMT_GLOBALHEADER) v.codec->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
  AVDictionary* options = nullptr;
  av_dict_set(&options, "preset", "medium", 0);
  av_dict_set(&options, "crf", "23", 0);
  av_dict_set(&options, "threads", "1", 0);
  av_dict_set(&options, "x264-params", X264Instructions().c_str(), 0);
  ret = avcodec_open2(v.codec, h264, &options);
  av_dict_free(&options);
  if (ret < 0) fail("libx264 did not open", ret);
  ret = avcodec_parameters_from_context(v.stream->codecpar, v.codec);
  if (ret < 0) fail("stream parameters", ret);
  v.stream->time_base = v.codec->time_base;
  v.stream->avg_frame_rate = rate;
  ret = avio_open(&v.format->pb, tmp_path_.c_str(), AVIO_FLAG_WRITE);
  if (ret < 0) fail("cannot create " + tmp_path_, ret);
  ret = avformat_write_header(v.format, nullptr);
  if (ret < 0) fail("cannot write the MP4 header", ret);
  v.frame->format = AV_PIX_FMT_YUV420P;
  v.frame->width = width;
  v.frame->height = height;
  ret = av_frame_get_buffer(v.frame, 64);
  if (ret < 0) fail("out of memory", ret);
  for (AVBufferRef* b : v.frame->buf)  // the planes' padding too: nothing the encoder reads is left unwritten
    if (b) std::memset(b->data, 0, b->size);
}

VideoWriter::~VideoWriter() {
  if (!closed_) Discard();
}

void VideoWriter::Discard() {
  impl_.reset();  // closes the file, which then goes
  std::error_code ec;
  std::filesystem::remove(tmp_path_, ec);
}

void VideoWriter::Write(const Image& frame, const std::string& caption) {
  FDB_CHECK(!closed_);
  FDB_CHECK(frame.width == width_ && frame.height == height_);
  FDB_CHECK(frame.rgb.size() == size_t(width_) * height_ * 3);
  Impl& v = *impl_;
  cv::Mat(height_, width_, CV_8UC3, const_cast<uint8_t*>(frame.rgb.data())).copyTo(v.rgb);
  if (!caption.empty()) {
    const double scale = 0.35 * width_ / 256.0;
    cv::rectangle(v.rgb, cv::Point(0, height_ - 16 * width_ / 256), cv::Point(width_, height_),
                  cv::Scalar(0, 0, 0), cv::FILLED);
    cv::putText(v.rgb, caption, cv::Point(3, height_ - 4 * width_ / 256), cv::FONT_HERSHEY_SIMPLEX, scale,
                cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  }
  const int ret = av_frame_make_writable(v.frame);
  if (ret < 0) throw Error(path_ + ": out of memory for a video frame (" + AvError(ret) + ")");
  // BT.601 limited range in 8-bit fixed point (the integer formulas of ITU-R BT.601's studio
  // levels); chroma from each 2x2 block's mean
  AVFrame& f = *v.frame;
  for (int y = 0; y < height_; ++y) {
    const uint8_t* in = v.rgb.ptr<uint8_t>(y);
    uint8_t* out = f.data[0] + size_t(y) * f.linesize[0];
    for (int x = 0; x < width_; ++x, in += 3)
      out[x] = uint8_t(((66 * in[0] + 129 * in[1] + 25 * in[2] + 128) >> 8) + 16);
  }
  for (int y = 0; y < height_ / 2; ++y) {
    const uint8_t* r0 = v.rgb.ptr<uint8_t>(2 * y);
    const uint8_t* r1 = v.rgb.ptr<uint8_t>(2 * y + 1);
    uint8_t* u = f.data[1] + size_t(y) * f.linesize[1];
    uint8_t* w = f.data[2] + size_t(y) * f.linesize[2];
    for (int x = 0; x < width_ / 2; ++x) {
      const int i = 6 * x;
      const int r = (r0[i] + r0[i + 3] + r1[i] + r1[i + 3] + 2) >> 2;
      const int g = (r0[i + 1] + r0[i + 4] + r1[i + 1] + r1[i + 4] + 2) >> 2;
      const int b = (r0[i + 2] + r0[i + 5] + r1[i + 2] + r1[i + 5] + 2) >> 2;
      u[x] = uint8_t(((-38 * r - 74 * g + 112 * b + 128) >> 8) + 128);
      w[x] = uint8_t(((112 * r - 94 * g - 18 * b + 128) >> 8) + 128);
    }
  }
  f.pts = frames_;
  v.Encode(&f, path_);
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
  closed_ = true;
  Impl& v = *impl_;
  std::string error;
  try {
    v.Encode(nullptr, path_);  // the frames x264 still holds
    const int ret = av_write_trailer(v.format);
    if (ret < 0) error = "the MP4 index was not written (" + AvError(ret) + ")";
    if (v.format->pb && v.format->pb->error < 0) error = "a write failed (" + AvError(v.format->pb->error) + ")";
  } catch (const Error& e) {
    error = e.what();
  }
  impl_.reset();  // closes the file
  // a video cut short (a full disk) is not published; the box check also catches what FFmpeg
  // did not report
  const std::string problem = error.empty() ? Mp4Problem(tmp_path_) : error;
  if (!problem.empty()) {
    std::error_code ec;
    const uint64_t bytes = std::filesystem::file_size(tmp_path_, ec);
    Discard();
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
