// The image stage of frames that live in a video (stages.hpp): each video decoded once, in
// order, by one thread (video.hpp), its frames resized and written by a TBB pipeline.
#include <tbb/parallel_pipeline.h>

#include <algorithm>
#include <atomic>
#include <map>
#include <memory>

#include "dgkit/core/error.hpp"
#include "stages.hpp"
#include "staging.hpp"
#include "video.hpp"

namespace fs = std::filesystem;

namespace dgkit::convert::detail {

std::vector<std::vector<std::size_t>> group_video_frames(const std::vector<Pending>& pending,
                                                         std::vector<std::size_t>& files) {
  std::vector<std::vector<std::size_t>> videos;
  std::map<std::pair<std::size_t, fs::path>, std::size_t> slot;
  for (std::size_t i = 0; i < pending.size(); ++i) {
    if (pending[i].video_frame < 0) {
      files.push_back(i);
      continue;
    }
    const auto [it, added] = slot.try_emplace({pending[i].seq, pending[i].src}, videos.size());
    if (added) videos.emplace_back();
    videos[it->second].push_back(i);
  }
  for (auto& v : videos)
    std::stable_sort(v.begin(), v.end(),
                     [&](std::size_t a, std::size_t b) { return pending[a].video_frame < pending[b].video_frame; });
  return videos;
}

namespace {

struct Decoded {
  std::size_t pending = 0;
  VideoFrame frame;  // converted to BGR in the parallel stage
};

}  // namespace

VideoCounts store_video_frames(std::vector<Pending>& pending, const std::vector<std::size_t>& frames,
                               const SourceSequence& s, OutputStage& output, const ConvertOptions& opts, int threads,
                               ImageResults& r, const std::function<void()>& tick) {
  VideoCounts n;
  std::vector<std::size_t> todo;
  for (const std::size_t i : frames) {
    const std::string rel = stored_image(pending[i], s);
    pending[i].frame.image = rel;
    if (output.resuming() && output.writer().adopt_existing(rel)) {
      ++n.reused;
      tick();
    } else {
      todo.push_back(i);
    }
  }
  if (todo.empty()) return n;
  const fs::path& video = pending[todo.front()].src;
  const auto fail = [&](std::size_t i, const std::string& why) {
    r.failed[i] = 1;
    r.fail_msg[i] = video.string() + " frame " + std::to_string(pending[i].video_frame) + ": " + why;
    tick();
  };
  std::unique_ptr<VideoDecoder> dec;
  try {
    dec = std::make_unique<VideoDecoder>(video, threads);
  } catch (const DataError& e) {
    for (const std::size_t i : todo) fail(i, e.what());
    return n;
  }
  std::size_t k = 0;  // the next frame of todo to produce
  std::atomic<std::int64_t> written{0};
  tbb::parallel_pipeline(
      static_cast<std::size_t>(std::max(2, 2 * threads)),
      tbb::make_filter<void, Decoded>(tbb::filter_mode::serial_in_order, [&](tbb::flow_control& fc) -> Decoded {
        VideoFrame img;
        while (k < todo.size()) {
          if (!dec->next(img)) {
            const std::string why = dec->error().empty()
                                        ? "the video ends after " + std::to_string(dec->frames()) + " frames"
                                        : dec->error();
            for (; k < todo.size(); ++k) fail(todo[k], why);
            break;
          }
          const std::int64_t f = dec->frames() - 1;
          while (k < todo.size() && pending[todo[k]].video_frame < f) fail(todo[k++], "given twice");
          if (k < todo.size() && pending[todo[k]].video_frame == f) return {todo[k++], std::move(img)};
        }
        fc.stop();
        return {};
      }) & tbb::make_filter<Decoded, void>(tbb::filter_mode::parallel, [&](Decoded d) {
        cv::Mat bgr;
        d.frame.to_bgr(bgr);  // here, in parallel: the serial stage only decodes
        r.native[d.pending] = bgr.size();
        put_resized(bgr, pending[d.pending].frame.image, video, output, opts);
        ++written;
        tick();
      }));
  n.written = written;
  return n;
}

}  // namespace dgkit::convert::detail
