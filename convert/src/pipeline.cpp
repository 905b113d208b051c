#include "dgkit/convert/pipeline.hpp"

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <cmath>
#include <mutex>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>

#include "dgkit/core/checksum.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/core/pose.hpp"
#include "dgkit/core/progress.hpp"
#include "dgkit/core/text.hpp"
#include "staging.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace dgkit::convert {

using detail::kJournal;

namespace {

struct Lut {
  cv::Mat map_u, map_v;  // CV_32FC1, native size
};

// Loads a RobotCar-SDK-layout LUT: width*height float64 u values, then as many v values,
// row-major over the output image.
Lut load_lut(const fs::path& file, const std::optional<CameraModel>& camera) {
  if (!camera)
    throw DataError(file.string(), 0, "an undistortion LUT needs the camera model's native image size");
  const std::string body = read_file(file);
  const std::size_t n = static_cast<std::size_t>(camera->width) * static_cast<std::size_t>(camera->height);
  if (body.size() != 2 * n * sizeof(double))
    throw DataError(file.string(), 0, "undistortion LUT: expected " + std::to_string(2 * n * sizeof(double)) +
                                          " bytes (float64 u and v planes of " +
                                          std::to_string(camera->width) + "x" +
                                          std::to_string(camera->height) + "), found " +
                                          std::to_string(body.size()));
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

// Reads and decodes one source image; empty with err set when it cannot be used.
cv::Mat decode_image(const fs::path& file, const ImageDecode& d, const Lut* lut, cv::Size& native,
                     std::string& err) {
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
  if (!d.bayer.empty()) {
    if (img.channels() != 1) {
      err = file.string() + ": expected a 1-channel " + d.bayer + " Bayer image, found " +
            std::to_string(img.channels()) + " channels";
      return {};
    }
    if (img.depth() != CV_8U && img.depth() != CV_16U) {
      err = file.string() + ": Bayer image must be 8 or 16 bits per pixel";
      return {};
    }
    cv::Mat bgr;
    cv::cvtColor(img, bgr, bayer_code(d.bayer));
    img = bgr;
  }
  if (lut) {
    if (lut->map_u.size() != img.size()) {
      err = file.string() + ": image size " + std::to_string(img.cols) + "x" + std::to_string(img.rows) +
            " differs from the undistortion LUT's";
      return {};
    }
    cv::Mat und;
    cv::remap(img, und, lut->map_u, lut->map_v, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
    img = und;
  }
  if (d.crop_w > 0) {
    const cv::Rect r(d.crop_x, d.crop_y, d.crop_w, d.crop_h);
    if ((r & cv::Rect(0, 0, img.cols, img.rows)) != r) {
      err = file.string() + ": crop " + std::to_string(d.crop_x) + "," + std::to_string(d.crop_y) + "," +
            std::to_string(d.crop_w) + "," + std::to_string(d.crop_h) + " does not fit the " +
            std::to_string(img.cols) + "x" + std::to_string(img.rows) + " image";
      return {};
    }
    img = img(r).clone();
  }
  return img;
}

struct Pending {
  std::size_t seq = 0;
  Frame frame;
  fs::path src;
  std::int64_t record = 0;
};

}  // namespace

std::string ConvertOptions::check() const {
  if (images != "copy" && images != "reference")
    return "--images: expected 'copy' or 'reference', got '" + images + "'";
  if (width < 8 || width > 8192 || height < 8 || height > 8192)
    return "--width/--height: expected 8..8192 pixels, got " + std::to_string(width) + "x" +
           std::to_string(height);
  if (!(gap_factor > 1.0) || !std::isfinite(gap_factor))
    return "--gap-factor: expected a number > 1";
  if (!(pose_tolerance_s >= 0.0) || !std::isfinite(pose_tolerance_s))
    return "--pose-tolerance: expected a non-negative number of seconds";
  if (!(max_pose_gap_s > 0.0) || !std::isfinite(max_pose_gap_s))
    return "--max-pose-gap: expected a positive number of seconds";
  if (threads < 0) return "--threads: expected 0 (all cores) or a positive count";
  if (origin && (std::abs(origin->lat) > 90 || std::abs(origin->lon) > 180 ||
                 !std::isfinite(origin->alt)))
    return "--origin: latitude/longitude out of range";
  return {};
}

std::vector<std::size_t> increasing_subset(const std::vector<std::int64_t>& t) {
  // run[i]: length of the longest strictly increasing run of stamps starting at i, from a
  // patience sort of the reversed, negated stamps (O(n log n)).
  const std::size_t n = t.size();
  std::vector<std::size_t> run(n);
  std::vector<std::int64_t> tails;  // tails[k]: largest stamp that starts a run of k + 1
  for (std::size_t i = n; i-- > 0;) {
    // A run of k + 1 can start at t[i] when some run of k starts above it.
    const auto pos = std::lower_bound(tails.begin(), tails.end(), t[i],
                                      [](std::int64_t a, std::int64_t b) { return a > b; });
    run[i] = static_cast<std::size_t>(pos - tails.begin()) + 1;
    if (pos == tails.end()) tails.push_back(t[i]);
    else *pos = t[i];
  }
  // The earliest positions that still allow the longest run: a clean stream keeps every
  // record, and where two choices are equally long the earlier records are kept.
  std::vector<std::size_t> kept;
  std::size_t need = tails.size();
  for (std::size_t i = 0; i < n && need > 0; ++i) {
    if (run[i] != need || (!kept.empty() && t[i] <= t[kept.back()])) continue;
    kept.push_back(i);
    --need;
  }
  return kept;
}

std::vector<std::size_t> check_order(const std::vector<std::int64_t>& t,
                                     const std::vector<std::int64_t>& records,
                                     const std::string& sequence, const std::string& stream,
                                     std::vector<QaFinding>& qa) {
  // One bad stamp (a jump into the future or the past) drops only itself, not the rest of
  // the stream as a greedy "keep what is after the last kept" scan would.
  const std::vector<std::size_t> kept = increasing_subset(t);
  for (std::size_t k = 0, i = 0; i < t.size(); ++i) {
    if (k < kept.size() && kept[k] == i) { ++k; continue; }
    const bool has_prev = k > 0, has_next = k < kept.size();
    const std::int64_t prev = has_prev ? t[kept[k - 1]] : 0, next = has_next ? t[kept[k]] : 0;
    const bool dup = (has_prev && t[i] == prev) || (has_next && t[i] == next);
    std::string where;
    if (has_prev) where += "after record " + std::to_string(records[kept[k - 1]]) + " at " + std::to_string(prev) + " ns";
    if (has_prev && has_next) where += " and ";
    if (has_next) where += "before record " + std::to_string(records[kept[k]]) + " at " + std::to_string(next) + " ns";
    qa.push_back({sequence, dup ? "duplicate_time" : "non_monotonic_time", records[i],
                  stream + " record " + std::to_string(records[i]) + " at " + std::to_string(t[i]) +
                      " ns is out of order (" + where + "); dropped"});
  }
  return kept;
}

std::vector<std::size_t> check_stream(const std::vector<std::int64_t>& t,
                                      const std::vector<std::int64_t>& records,
                                      const std::string& sequence, const std::string& stream,
                                      double gap_factor, std::vector<QaFinding>& qa) {
  const std::vector<std::size_t> kept = check_order(t, records, sequence, stream, qa);
  if (kept.size() < 3) return kept;
  std::vector<std::int64_t> steps;
  for (std::size_t k = 1; k < kept.size(); ++k) steps.push_back(t[kept[k]] - t[kept[k - 1]]);
  std::vector<std::int64_t> sorted = steps;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2),
                   sorted.end());
  const double median = static_cast<double>(sorted[sorted.size() / 2]);
  for (std::size_t k = 0; k < steps.size(); ++k) {
    if (static_cast<double>(steps[k]) > gap_factor * median) {
      qa.push_back({sequence, "gap", records[kept[k + 1]],
                    stream + ": " + text::format_double(static_cast<double>(steps[k]) * 1e-9) +
                        " s before record " + std::to_string(records[kept[k + 1]]) + " (median " +
                        text::format_double(median * 1e-9) + " s)"});
    }
  }
  return kept;
}

ConvertSummary convert(std::vector<SourceSequence> seqs, const std::string& source_kind,
                       const fs::path& out, const ConvertOptions& opts,
                       const std::string& provenance_in) {
  const auto t_start = std::chrono::steady_clock::now();
  if (const std::string err = opts.check(); !err.empty()) throw UsageError(err);
  if (seqs.empty()) throw UsageError("no input given");
  {
    std::set<std::string> names;
    for (const auto& s : seqs) {
      if (!text::is_safe_name(s.env))
        throw UsageError("--env: '" + s.env + "' is not a valid label ([A-Za-z0-9_.+-])");
      if (!names.insert(s.name).second)
        throw UsageError("sequence '" + s.name + "' is given twice");
    }
  }
  json provenance = json::parse(provenance_in);
  const std::string recipe = detail::recipe_of(provenance, seqs, source_kind);
  provenance["recipe"] = recipe;

  ConvertSummary summary;
  std::vector<QaFinding>& qa = summary.qa;

  // Origin: explicit, else a reader's hint (map georeference), else the first pose of the
  // first sequence that has one.
  std::optional<GeoPoint> origin = opts.origin;
  for (const auto& s : seqs)
    if (!origin && s.origin_hint) origin = s.origin_hint;
  for (const auto& s : seqs)
    if (!origin && !s.poses.empty()) origin = s.poses.front().geo;
  if (!origin) throw DataError(seqs.front().source, 0, "no pose records in any input");
  const LocalFrame frame(opts.frame, *origin);

  // Pose and image streams -> frames at image times.
  std::vector<Sequence> out_seqs;
  std::vector<Pending> pending;
  for (std::size_t si = 0; si < seqs.size(); ++si) {
    SourceSequence& s = seqs[si];
    for (QaFinding q : s.qa) {  // readers quote file content: escape it for terminal and JSON
      q.detail = text::printable(q.detail);
      qa.push_back(std::move(q));
    }
    std::vector<std::int64_t> pt, it, pr, ir;
    for (const auto& p : s.poses) {
      pt.push_back(p.t_ns);
      pr.push_back(p.record);
    }
    for (const auto& im : s.images) {
      it.push_back(im.t_ns);
      ir.push_back(im.record);
    }
    const auto pk = check_stream(pt, pr, s.name, "poses", opts.gap_factor, qa);
    const auto ik = check_stream(it, ir, s.name, "images", opts.gap_factor, qa);

    std::vector<std::int64_t> ts;
    std::vector<PoseSample> poses;
    for (std::size_t k : pk) {
      const PoseRecord& r = s.poses[k];
      const Eigen::Matrix3d R = frame.enu_to_frame(r.geo);
      PoseSample ps;
      ps.p = frame.forward(r.geo);
      ps.q = (Eigen::Quaterniond(R) * r.q_local).normalized();
      ps.v = R * r.v_local;
      ts.push_back(r.t_ns);
      poses.push_back(ps);
    }
    Sequence seq;
    seq.info.name = s.name;
    seq.info.env = s.env;
    seq.info.source = s.source;
    const auto tol = static_cast<std::int64_t>(std::llround(opts.pose_tolerance_s * 1e9));
    const auto max_gap = static_cast<std::int64_t>(std::llround(opts.max_pose_gap_s * 1e9));
    for (std::size_t k : ik) {
      const ImageRecord& im = s.images[k];
      const std::int64_t t = im.t_ns;
      PoseSample ps;
      if (ts.empty()) {
        qa.push_back({s.name, "no_pose", im.record, "no pose records; frame dropped"});
        continue;
      }
      const auto up = std::upper_bound(ts.begin(), ts.end(), t);
      if (up == ts.begin() || (up == ts.end() && t > ts.back())) {
        const std::size_t n = up == ts.begin() ? 0 : ts.size() - 1;
        const std::int64_t dt = t - ts[n];
        if (std::abs(dt) > tol) {
          qa.push_back({s.name, "no_pose", im.record,
                        "image time " + std::to_string(t) + " ns is " +
                            text::format_double(static_cast<double>(dt) * 1e-9) +
                            " s outside the pose range; frame dropped"});
          continue;
        }
        ps = poses[n];
        ps.p += ps.v * (static_cast<double>(dt) * 1e-9);
      } else {
        const std::size_t b = static_cast<std::size_t>(up - ts.begin());
        const std::size_t a = b - 1;
        if (ts[a] == t) {
          ps = poses[a];
        } else {
          if (ts[b] - ts[a] > max_gap) {
            qa.push_back({s.name, "pose_gap", im.record,
                          "image time falls in a " +
                              text::format_double(static_cast<double>(ts[b] - ts[a]) * 1e-9) +
                              " s gap between poses; frame dropped"});
            continue;
          }
          const double w = static_cast<double>(t - ts[a]) / static_cast<double>(ts[b] - ts[a]);
          ps = interpolate(poses[a], poses[b], w);
        }
      }
      Frame f;
      f.t_ns = t;
      f.p = ps.p;
      const Eigen::Vector3d rpy = rpy_from_quat(ps.q);
      f.roll = rpy.x();
      f.pitch = rpy.y();
      f.yaw = rpy.z();
      f.v = ps.v;
      f.speed = ps.v.norm();
      f.geo = frame.reverse(ps.p);
      Pending pend;
      pend.seq = si;
      pend.frame = f;
      pend.src = im.file;
      pend.record = im.record;
      pending.push_back(std::move(pend));
    }
    out_seqs.push_back(std::move(seq));
  }

  if (opts.strict && !qa.empty()) {
    std::string msg = std::to_string(qa.size()) + " QA finding(s) with --strict; first: ";
    msg += qa.front().sequence + ": " + qa.front().kind + ": " + qa.front().detail;
    throw DataError(msg);
  }

  // Output.
  const detail::OutputPlan plan = detail::prepare_output(out, recipe, opts.overwrite);
  const bool resuming = plan.resuming;
  const bool staged = plan.dir != out;
  // A failed replacement gives its space back (a full disk) and leaves the old dataset alone.
  struct StagingGuard {
    fs::path dir;
    bool armed;
    ~StagingGuard() {
      std::error_code ec;
      if (armed) fs::remove_all(dir, ec);
    }
  } guard{plan.dir, staged};
  DatasetWriter writer(plan.dir);
  write_file_atomic(plan.dir / kJournal, json{{"recipe", recipe}}.dump() + "\n");

  const bool copy = opts.images == "copy";
  std::vector<int> failed(pending.size(), 0);  // 1 unreadable
  std::vector<std::string> fail_msg(pending.size());
  std::vector<cv::Size> native(pending.size());
  std::atomic<std::int64_t> reused{0}, written{0};
  std::vector<std::optional<Lut>> luts(seqs.size());
  for (std::size_t si = 0; si < seqs.size(); ++si) {
    const ImageDecode& d = seqs[si].decode;
    if (!d.bayer.empty() && bayer_code(d.bayer) < 0)
      throw UsageError("unknown Bayer pattern '" + d.bayer + "' (GBRG, RGGB, BGGR or GRBG)");
    if (d.crop_w < 0 || d.crop_h < 0 || d.crop_x < 0 || d.crop_y < 0 || (d.crop_w == 0) != (d.crop_h == 0))
      throw UsageError("--crop: expected X,Y,W,H with X, Y >= 0 and W, H > 0");
    if (copy && !d.lut.empty()) luts[si] = load_lut(d.lut, seqs[si].camera);
  }
  {
    Progress progress("dgconvert " + source_kind, static_cast<std::int64_t>(pending.size()),
                      opts.progress && copy);
    const int threads = opts.threads > 0 ? opts.threads : static_cast<int>(tbb::info::default_concurrency());
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism,
                           static_cast<std::size_t>(threads));
    const int cv_threads = cv::getNumThreads();
    cv::setNumThreads(1);  // parallel over images instead of inside each resize
    tbb::parallel_for(std::size_t{0}, pending.size(), [&](std::size_t i) {
      Pending& p = pending[i];
      const std::string& seqname = out_seqs[p.seq].info.name;
      if (!copy) {
        p.frame.image = fs::relative(p.src, seqs[p.seq].image_root).generic_string();
        return;
      }
      const std::string rel = std::string(kImagesDir) + "/" + seqname + "/" +
                              p.src.stem().string() + ".png";
      p.frame.image = rel;
      if (resuming && writer.adopt_existing(rel)) {
        ++reused;
        progress.tick();
        return;
      }
      const auto& lut = luts[p.seq];
      cv::Mat img = decode_image(p.src, seqs[p.seq].decode, lut ? &*lut : nullptr, native[i], fail_msg[i]);
      if (img.empty()) {
        failed[i] = 1;
        progress.tick();
        return;
      }
      cv::Mat small;
      cv::resize(img, small, cv::Size(opts.width, opts.height), 0, 0, cv::INTER_AREA);
      std::vector<std::uint8_t> png;
      if (!cv::imencode(".png", small, png))
        throw DataError(p.src.string(), 0, "PNG encoding failed");
      writer.put_file(rel, png);
      ++written;
      progress.tick();
    });
    cv::setNumThreads(cv_threads);
    progress.finish();
  }
  summary.images_reused = reused;
  summary.images_written = written;

  for (std::size_t i = 0; i < pending.size(); ++i)
    if (failed[i])
      qa.push_back({out_seqs[pending[i].seq].info.name, "unreadable_image", pending[i].record,
                    fail_msg[i] + "; frame dropped"});

  // Camera models of the stored images, from each sequence's native model.
  for (std::size_t si = 0; si < seqs.size(); ++si) {
    if (!seqs[si].camera) continue;
    CameraModel c = *seqs[si].camera;
    const ImageDecode& d = seqs[si].decode;
    if (copy && d.crop_w > 0) {
      c.cx -= d.crop_x;
      c.cy -= d.crop_y;
      c.width = d.crop_w;
      c.height = d.crop_h;
    }
    if (copy) {
      const double sx = static_cast<double>(opts.width) / c.width;
      const double sy = static_cast<double>(opts.height) / c.height;
      c.fx *= sx;
      c.fy *= sy;
      c.cx = (c.cx + 0.5) * sx - 0.5;  // pixel centres at integer coordinates
      c.cy = (c.cy + 0.5) * sy - 0.5;
      c.width = opts.width;
      c.height = opts.height;
    }
    out_seqs[si].info.camera = c;
  }
  for (std::size_t i = 0; i < pending.size(); ++i) {
    if (failed[i]) continue;
    const auto& cam = seqs[pending[i].seq].camera;
    if (copy && cam && native[i] != cv::Size() &&
        (native[i].width != cam->width || native[i].height != cam->height))
      qa.push_back({out_seqs[pending[i].seq].info.name, "image_size", pending[i].record,
                    pending[i].src.string() + " is " + std::to_string(native[i].width) + "x" +
                        std::to_string(native[i].height) + ", calibration says " +
                        std::to_string(cam->width) + "x" + std::to_string(cam->height)});
  }
  if (opts.strict && !qa.empty())
    throw DataError(std::to_string(qa.size()) + " QA finding(s) with --strict; first: " +
                    qa.front().sequence + ": " + qa.front().kind + ": " + qa.front().detail);
  for (std::size_t i = 0; i < pending.size(); ++i) {
    if (failed[i]) continue;
    Sequence& s = out_seqs[pending[i].seq];
    pending[i].frame.index = static_cast<std::int64_t>(s.frames.size());
    s.frames.push_back(std::move(pending[i].frame));
  }

  Manifest m;
  m.source_kind = source_kind;
  m.frame = opts.frame;
  m.origin = *origin;
  m.image_mode = opts.images;
  m.image_width = copy ? opts.width : 0;
  m.image_height = copy ? opts.height : 0;
  for (std::size_t si = 0; si < out_seqs.size(); ++si) {
    out_seqs[si].info.frames = static_cast<std::int64_t>(out_seqs[si].frames.size());
    if (!copy) out_seqs[si].info.image_root = fs::absolute(seqs[si].image_root).lexically_normal().string();
    m.sequences.push_back(out_seqs[si].info);
    summary.frames += out_seqs[si].info.frames;
  }
  m.qa = qa;
  m.provenance_json = provenance.dump();
  writer.commit(std::move(m), out_seqs);
  std::error_code ec;
  fs::remove(plan.dir / kJournal, ec);
  if (staged) {
    guard.armed = false;
    fs::create_directories(plan.dir / kImagesDir);  // (replaces the old images even when empty)
    detail::finish_staged(out);
  }
  summary.sequences = static_cast<std::int64_t>(out_seqs.size());
  summary.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return summary;
}

}  // namespace dgkit::convert
