// The stages of convert() on images: decoding (Bayer, LUT, crop), parallel resizing and
// writing, and the cameras of the stored images (stages.hpp).
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/core/progress.hpp"
#include "stages.hpp"
#include "staging.hpp"

namespace fs = std::filesystem;

namespace dgkit::convert::detail {

Lut load_lut(const fs::path& file, const std::optional<CameraModel>& camera) {
  if (!camera) throw DataError(file.string(), 0, "an undistortion LUT needs the camera model's native image size");
  const std::string body = read_file(file);
  const std::size_t n = static_cast<std::size_t>(camera->width) * static_cast<std::size_t>(camera->height);
  if (body.size() != 2 * n * sizeof(double))
    throw DataError(file.string(), 0,
                    "undistortion LUT: expected " + std::to_string(2 * n * sizeof(double)) +
                        " bytes (float64 u and v planes of " + std::to_string(camera->width) + "x" +
                        std::to_string(camera->height) + "), found " + std::to_string(body.size()));
  Lut lut;
  lut.map_u.create(camera->height, camera->width, CV_32FC1);
  lut.map_v.create(camera->height, camera->width, CV_32FC1);
  for (std::size_t i = 0; i < n; ++i) {
    double u, v;
    std::memcpy(&u, body.data() + i * sizeof(double), sizeof(double));
    std::memcpy(&v, body.data() + (n + i) * sizeof(double), sizeof(double));
    if (!std::isfinite(u) || !std::isfinite(v))
      throw DataError(file.string(), 0, "undistortion LUT: entry " + std::to_string(i) + " is not finite");
    lut.map_u.at<float>(static_cast<int>(i)) = static_cast<float>(u);
    lut.map_v.at<float>(static_cast<int>(i)) = static_cast<float>(v);
  }
  return lut;
}

// OpenCV names Bayer conversions after the second row's second and third pixels, not after
// the sensor pattern read from the top-left: GBRG (row 0 "G B", row 1 "R G") is BayerGR.
int bayer_code(const std::string& pattern) {
  if (pattern == "GBRG") return cv::COLOR_BayerGR2BGR;
  if (pattern == "RGGB") return cv::COLOR_BayerBG2BGR;
  if (pattern == "BGGR") return cv::COLOR_BayerRG2BGR;
  if (pattern == "GRBG") return cv::COLOR_BayerGB2BGR;
  return -1;
}

namespace {

// A Bayer image demosaiced, or empty with err set.
cv::Mat demosaic(const cv::Mat& img, const fs::path& file, const std::string& bayer, std::string& err) {
  if (img.channels() != 1) {
    err = file.string() + ": expected a 1-channel " + bayer + " Bayer image, found " + std::to_string(img.channels()) +
          " channels";
    return {};
  }
  if (img.depth() != CV_8U && img.depth() != CV_16U) {
    err = file.string() + ": Bayer image must be 8 or 16 bits per pixel";
    return {};
  }
  cv::Mat bgr;
  cv::cvtColor(img, bgr, bayer_code(bayer));
  return bgr;
}

// The image remapped through the LUT, or empty with err set.
cv::Mat undistort(const cv::Mat& img, const fs::path& file, const Lut& lut, std::string& err) {
  if (lut.map_u.size() != img.size()) {
    err = file.string() + ": image size " + std::to_string(img.cols) + "x" + std::to_string(img.rows) +
          " differs from the undistortion LUT's";
    return {};
  }
  cv::Mat und;
  cv::remap(img, und, lut.map_u, lut.map_v, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  return und;
}

// The decoding's crop of the image, or empty with err set.
cv::Mat crop(const cv::Mat& img, const fs::path& file, const ImageDecode& d, std::string& err) {
  const cv::Rect r(d.crop_x, d.crop_y, d.crop_w, d.crop_h);
  if ((r & cv::Rect(0, 0, img.cols, img.rows)) != r) {
    err = file.string() + ": crop " + std::to_string(d.crop_x) + "," + std::to_string(d.crop_y) + "," +
          std::to_string(d.crop_w) + "," + std::to_string(d.crop_h) + " does not fit the " + std::to_string(img.cols) +
          "x" + std::to_string(img.rows) + " image";
    return {};
  }
  return img(r).clone();
}

}  // namespace

cv::Mat decode_image(const fs::path& file, const ImageDecode& d, const Lut* lut, cv::Size& native, std::string& err) {
  if (d.bayer.empty() && !lut && d.crop_w == 0) {
    cv::Mat img = cv::imread(file.string(), cv::IMREAD_COLOR);
    if (img.empty()) err = file.string() + ": not a readable image";
    native = img.size();
    return img;
  }
  cv::Mat img = cv::imread(file.string(), d.bayer.empty() ? cv::IMREAD_COLOR : cv::IMREAD_UNCHANGED);
  if (img.empty()) {
    err = file.string() + ": not a readable image";
    return {};
  }
  native = img.size();
  if (!d.bayer.empty() && (img = demosaic(img, file, d.bayer, err)).empty()) return {};
  if (lut && (img = undistort(img, file, *lut, err)).empty()) return {};
  if (d.crop_w > 0) return crop(img, file, d, err);
  return img;
}

std::vector<std::optional<Lut>> prepare_decoding(const std::vector<SourceSequence>& seqs, bool copy) {
  std::vector<std::optional<Lut>> luts(seqs.size());
  for (std::size_t si = 0; si < seqs.size(); ++si) {
    const ImageDecode& d = seqs[si].decode;
    if (!d.bayer.empty() && bayer_code(d.bayer) < 0)
      throw UsageError("unknown Bayer pattern '" + d.bayer + "' (GBRG, RGGB, BGGR or GRBG)");
    if (d.crop_w < 0 || d.crop_h < 0 || d.crop_x < 0 || d.crop_y < 0 || (d.crop_w == 0) != (d.crop_h == 0))
      throw UsageError("sequence '" + seqs[si].name + "': image crop " + std::to_string(d.crop_x) + "," +
                       std::to_string(d.crop_y) + "," + std::to_string(d.crop_w) + "," + std::to_string(d.crop_h) +
                       ": expected X,Y,W,H with X, Y >= 0 and W, H > 0");
    if (copy && !d.lut.empty()) luts[si] = load_lut(d.lut, seqs[si].camera);
  }
  return luts;
}

std::string stored_image(const Pending& p, const SourceSequence& s) {
  std::string stem = p.src.stem().string();
  if (p.video_frame >= 0) {
    stem = std::to_string(p.video_frame);
    stem.insert(0, stem.size() < 6 ? 6 - stem.size() : 0, '0');
  }
  return std::string(kImagesDir) + "/" + s.name + "/" + stem + ".png";
}

void put_resized(const cv::Mat& img, const std::string& rel, const fs::path& src, OutputStage& output,
                 const ConvertOptions& opts) {
  cv::Mat small;
  cv::resize(img, small, cv::Size(opts.width, opts.height), 0, 0, cv::INTER_AREA);
  std::vector<std::uint8_t> png;
  if (!cv::imencode(".png", small, png)) throw DataError(src.string(), 0, "PNG encoding failed");
  output.writer().put_file(rel, png);
}

namespace {

// Sets one pending frame's image; false when its image cannot be used (err set).
bool store_image(Pending& p, const SourceSequence& s, const Lut* lut, OutputStage& output, const ConvertOptions& opts,
                 cv::Size& native, std::string& err, std::atomic<std::int64_t>& written,
                 std::atomic<std::int64_t>& reused) {
  if (opts.images != "copy") {
    p.frame.image = fs::relative(p.src, s.image_root).generic_string();
    return true;
  }
  const std::string rel = stored_image(p, s);
  p.frame.image = rel;
  if (output.resuming() && output.writer().adopt_existing(rel)) {
    ++reused;
    return true;
  }
  const cv::Mat img = decode_image(p.src, s.decode, lut, native, err);
  if (img.empty()) return false;
  put_resized(img, rel, p.src, output, opts);
  ++written;
  return true;
}

}  // namespace

ImageResults store_images(std::vector<Pending>& pending, const std::vector<SourceSequence>& seqs,
                          const std::vector<std::optional<Lut>>& luts, OutputStage& output, const ConvertOptions& opts,
                          const std::string& source_kind) {
  const bool copy = opts.images == "copy";
  ImageResults r;
  r.failed.assign(pending.size(), 0);
  r.fail_msg.resize(pending.size());
  r.native.resize(pending.size());
  std::atomic<std::int64_t> reused{0}, written{0};
  Progress progress("dgconvert " + source_kind, static_cast<std::int64_t>(pending.size()), opts.progress && copy);
  const int threads = opts.threads > 0 ? opts.threads : static_cast<int>(tbb::info::default_concurrency());
  tbb::global_control gc(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
  const int cv_threads = cv::getNumThreads();
  cv::setNumThreads(1);  // parallel over images instead of inside each resize
  std::vector<std::size_t> files;
  const auto videos = group_video_frames(pending, files);
  tbb::parallel_for(std::size_t{0}, files.size(), [&](std::size_t k) {
    const std::size_t i = files[k];
    Pending& p = pending[i];
    const auto& lut = luts[p.seq];
    const bool ok =
        store_image(p, seqs[p.seq], lut ? &*lut : nullptr, output, opts, r.native[i], r.fail_msg[i], written, reused);
    if (!ok) r.failed[i] = 1;
    if (copy) progress.tick();
  });
  for (const auto& frames : videos) {
    const VideoCounts n = store_video_frames(pending, frames, seqs[pending[frames.front()].seq], output, opts, threads,
                                             r, [&] { progress.tick(); });
    written += n.written;
    reused += n.reused;
  }
  cv::setNumThreads(cv_threads);
  progress.finish();
  r.written = written;
  r.reused = reused;
  return r;
}

void report_unreadable(const std::vector<Pending>& pending, const std::vector<SourceSequence>& seqs,
                       const ImageResults& images, std::vector<QaFinding>& qa) {
  for (std::size_t i = 0; i < pending.size(); ++i)
    if (images.failed[i])
      qa.push_back(
          {seqs[pending[i].seq].name, "unreadable_image", pending[i].record, images.fail_msg[i] + "; frame dropped"});
}

CameraModel stored_camera(const CameraModel& native, const ImageDecode& d, const ConvertOptions& opts) {
  if (opts.images != "copy") return native;
  CameraIntrinsics k = native;
  if (d.crop_w > 0) k = k.cropped(d.crop_x, d.crop_y, d.crop_w, d.crop_h);
  return native.with(k.resized(opts.width, opts.height));
}

void check_image_sizes(const std::vector<Pending>& pending, const std::vector<SourceSequence>& seqs,
                       const ImageResults& images, const ConvertOptions& opts, std::vector<QaFinding>& qa) {
  if (opts.images != "copy") return;
  for (std::size_t i = 0; i < pending.size(); ++i) {
    const auto& cam = seqs[pending[i].seq].camera;
    const cv::Size& n = images.native[i];
    if (images.failed[i] || !cam || n == cv::Size() || (n.width == cam->width && n.height == cam->height)) continue;
    qa.push_back({seqs[pending[i].seq].name, "image_size", pending[i].record,
                  pending[i].src.string() + " is " + std::to_string(n.width) + "x" + std::to_string(n.height) +
                      ", calibration says " + std::to_string(cam->width) + "x" + std::to_string(cam->height)});
  }
}

}  // namespace dgkit::convert::detail
