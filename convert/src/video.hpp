#pragma once
// Video streams through FFmpeg's libavformat/libavcodec (internal to convert/src): a probe that
// reads every packet without decoding them (frame count and size, for a reader's QA before
// anything is written), and a decoder that yields the frames in display order as 8-bit BGR.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <string>

struct AVFrame;

namespace dgkit::convert::detail {

struct VideoProbe {
  int width = 0, height = 0;
  std::int64_t frames = 0;  // video packets (one per frame in an elementary stream)
  std::string codec;        // FFmpeg's codec name, e.g. "hevc"
};

// Opens the file, decodes its first frame (an undecodable stream fails here) and counts the
// video packets. Throws DataError naming the file: not readable as a video, no video stream, no
// decodable frame.
VideoProbe probe_video(const std::filesystem::path& file);

// One decoded frame, as the decoder gave it (a reference to its buffers, no copy).
class VideoFrame {
 public:
  VideoFrame();
  ~VideoFrame();
  VideoFrame(VideoFrame&& o) noexcept;
  VideoFrame& operator=(VideoFrame&& o) noexcept;
  VideoFrame(const VideoFrame&) = delete;
  VideoFrame& operator=(const VideoFrame&) = delete;

  // The frame as 8-bit BGR (libswscale; thread-safe: each thread keeps its own converter).
  void to_bgr(cv::Mat& bgr) const;

 private:
  friend class VideoDecoder;
  AVFrame* frame_;
};

class VideoDecoder {
 public:
  // threads: libavcodec's decoding threads (0: its choice). Throws DataError like probe_video.
  VideoDecoder(const std::filesystem::path& file, int threads);
  ~VideoDecoder();
  VideoDecoder(const VideoDecoder&) = delete;
  VideoDecoder& operator=(const VideoDecoder&) = delete;

  // The next frame in display order (frame 0, 1, ...) as 8-bit BGR. False at the end of the
  // stream, or on a decoding error (error() set): the frames after an error are not returned,
  // since their number in the stream would no longer be certain.
  bool next(cv::Mat& bgr);
  // The same without the conversion, which the caller may do on another thread.
  bool next(VideoFrame& frame);
  // Frames returned so far.
  std::int64_t frames() const;
  // Empty, or why decoding stopped before the end of the stream.
  const std::string& error() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dgkit::convert::detail
