// Video probing and decoding through libavformat/libavcodec, frames converted to BGR with
// libswscale (video.hpp). FFmpeg's own log is silenced: its problems come back as DataError or
// VideoDecoder::error(), naming the file.
#include "video.hpp"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/error.h>
#include <libavutil/log.h>
#include <libswscale/swscale.h>
}

#include <mutex>

#include "dgkit/core/error.hpp"

namespace fs = std::filesystem;

namespace dgkit::convert::detail {

namespace {

std::string av_error(int code) {
  char buf[AV_ERROR_MAX_STRING_SIZE] = {};
  av_strerror(code, buf, sizeof buf);
  return buf;
}

void quiet_ffmpeg() {
  static std::once_flag once;
  std::call_once(once, [] { av_log_set_level(AV_LOG_QUIET); });
}

// An opened container with its best video stream; DataError naming the file otherwise.
struct Input {
  AVFormatContext* fmt = nullptr;
  int stream = -1;
  const AVCodec* codec = nullptr;

  explicit Input(const fs::path& file) {
    quiet_ffmpeg();
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) throw DataError(file.string(), 0, "missing file (expected a video)");
    if (fs::file_size(file, ec) == 0) throw DataError(file.string(), 0, "empty video file");
    int r = avformat_open_input(&fmt, file.c_str(), nullptr, nullptr);
    if (r < 0) throw DataError(file.string(), 0, "not readable as a video: " + av_error(r));
    if ((r = avformat_find_stream_info(fmt, nullptr)) < 0) {
      avformat_close_input(&fmt);
      throw DataError(file.string(), 0, "not readable as a video: " + av_error(r));
    }
    stream = av_find_best_stream(fmt, AVMEDIA_TYPE_VIDEO, -1, -1, &codec, 0);
    if (stream < 0 || !codec) {
      avformat_close_input(&fmt);
      throw DataError(file.string(), 0, "no decodable video stream");
    }
  }
  ~Input() { avformat_close_input(&fmt); }
  Input(const Input&) = delete;
  Input& operator=(const Input&) = delete;
};

}  // namespace

struct VideoDecoder::Impl {
  fs::path file;
  Input in;
  AVCodecContext* ctx = nullptr;
  AVPacket* pkt = av_packet_alloc();
  AVFrame* frame = av_frame_alloc();
  bool flushing = false, done = false;
  std::int64_t count = 0, packets = 0;
  std::string err;

  Impl(const fs::path& f, int threads) : file(f), in(f) {
    ctx = avcodec_alloc_context3(in.codec);
    int r = avcodec_parameters_to_context(ctx, in.fmt->streams[in.stream]->codecpar);
    ctx->thread_count = threads;
    if (r >= 0) r = avcodec_open2(ctx, in.codec, nullptr);
    if (r < 0) {
      release();
      throw DataError(f.string(), 0, "cannot open the " + std::string(in.codec->name) + " decoder: " + av_error(r));
    }
  }
  ~Impl() { release(); }
  void release() {
    av_frame_free(&frame);
    av_packet_free(&pkt);
    avcodec_free_context(&ctx);
  }

  bool stop(const std::string& why) {
    err = why;
    done = true;
    return false;
  }

  // Feeds one packet of the stream (or the end of it) to the decoder; false when it stopped.
  bool feed() {
    for (;;) {
      const int r = av_read_frame(in.fmt, pkt);
      if (r == AVERROR_EOF) {
        avcodec_send_packet(ctx, nullptr);
        flushing = true;
        return true;
      }
      if (r < 0) return stop("reading video packet " + std::to_string(packets) + ": " + av_error(r));
      if (pkt->stream_index != in.stream) {
        av_packet_unref(pkt);
        continue;
      }
      const int s = avcodec_send_packet(ctx, pkt);
      av_packet_unref(pkt);
      if (s < 0 && s != AVERROR(EAGAIN))
        return stop("decoding video packet " + std::to_string(packets) + " failed after " + std::to_string(count) +
                    " frames: " + av_error(s));
      ++packets;
      return true;
    }
  }
};

VideoFrame::VideoFrame() : frame_(av_frame_alloc()) {}
VideoFrame::~VideoFrame() { av_frame_free(&frame_); }
VideoFrame::VideoFrame(VideoFrame&& o) noexcept : frame_(o.frame_) { o.frame_ = nullptr; }
VideoFrame& VideoFrame::operator=(VideoFrame&& o) noexcept {
  std::swap(frame_, o.frame_);
  return *this;
}

void VideoFrame::to_bgr(cv::Mat& bgr) const {
  struct Cache {  // one converter per thread, reused while the frames keep their size and format
    SwsContext* sws = nullptr;
    ~Cache() { sws_freeContext(sws); }
  };
  thread_local Cache cache;
  const int w = frame_->width, h = frame_->height;
  cache.sws = sws_getCachedContext(cache.sws, w, h, static_cast<AVPixelFormat>(frame_->format), w, h, AV_PIX_FMT_BGR24,
                                   SWS_BILINEAR, nullptr, nullptr, nullptr);
  bgr.create(h, w, CV_8UC3);
  std::uint8_t* dst[1] = {bgr.data};
  const int stride[1] = {static_cast<int>(bgr.step)};
  sws_scale(cache.sws, frame_->data, frame_->linesize, 0, h, dst, stride);
}

VideoDecoder::VideoDecoder(const fs::path& file, int threads) : impl_(std::make_unique<Impl>(file, threads)) {}
VideoDecoder::~VideoDecoder() = default;

bool VideoDecoder::next(cv::Mat& bgr) {
  VideoFrame f;
  if (!next(f)) return false;
  f.to_bgr(bgr);
  return true;
}

bool VideoDecoder::next(VideoFrame& out) {
  Impl& d = *impl_;
  while (!d.done) {
    const int r = avcodec_receive_frame(d.ctx, d.frame);
    if (r == 0) {
      av_frame_unref(out.frame_);
      av_frame_move_ref(out.frame_, d.frame);
      ++d.count;
      return true;
    }
    if (r == AVERROR_EOF) {
      d.done = true;
      break;
    }
    if (r != AVERROR(EAGAIN))
      return d.stop("decoding failed after " + std::to_string(d.count) + " frames: " + av_error(r));
    if (d.flushing) {
      d.done = true;
      break;
    }
    if (!d.feed()) return false;
  }
  return false;
}

std::int64_t VideoDecoder::frames() const { return impl_->count; }
const std::string& VideoDecoder::error() const { return impl_->err; }

VideoProbe probe_video(const fs::path& file) {
  VideoProbe p;
  {
    VideoDecoder dec(file, 1);
    cv::Mat first;
    if (!dec.next(first))
      throw DataError(file.string(), 0,
                      "no decodable frame" + (dec.error().empty() ? std::string() : ": " + dec.error()));
    p.width = first.cols;
    p.height = first.rows;
  }
  Input in(file);
  p.codec = in.codec->name;
  AVPacket* pkt = av_packet_alloc();
  int r;
  while ((r = av_read_frame(in.fmt, pkt)) >= 0) {
    if (pkt->stream_index == in.stream) ++p.frames;
    av_packet_unref(pkt);
  }
  av_packet_free(&pkt);
  if (r != AVERROR_EOF)
    throw DataError(file.string(), 0, "reading video packet " + std::to_string(p.frames) + ": " + av_error(r));
  return p;
}

}  // namespace dgkit::convert::detail
