// The stages of convert() on poses and frames: inputs, origin, interpolation to image times,
// --strict, and the dataset's sequences and manifest (stages.hpp).
#include <algorithm>
#include <cmath>
#include <set>

#include "dgkit/core/error.hpp"
#include "dgkit/core/text.hpp"
#include "stages.hpp"

namespace fs = std::filesystem;

namespace dgkit::convert::detail {

void validate_inputs(const std::vector<SourceSequence>& seqs, const ConvertOptions& opts) {
  throw_if_invalid(opts.check());
  if (seqs.empty()) throw UsageError("no input given");
  std::set<std::string> names;
  for (const auto& s : seqs) {
    if (!text::is_safe_name(s.env)) throw OptionError("env", "'" + s.env + "'", "not a valid label ([A-Za-z0-9_.+-])");
    if (!names.insert(s.name).second) throw UsageError("sequence '" + s.name + "' is given twice");
    if (opts.images != "copy" && !s.images.empty() && s.images.front().video_frame >= 0)
      throw OptionError("images", "'" + opts.images + "'",
                        "sequence '" + s.name + "' has its frames in a video (" + s.images.front().file.string() +
                            "), which only 'copy' can store");
  }
}

GeoPoint choose_origin(const std::vector<SourceSequence>& seqs, const std::optional<GeoPoint>& origin) {
  if (origin) return *origin;
  for (const auto& s : seqs)
    if (s.origin_hint) return *s.origin_hint;
  for (const auto& s : seqs)
    if (!s.poses.empty()) return s.poses.front().geo;
  throw DataError(seqs.front().source, 0, "no pose records in any input");
}

PoseTrack project_poses(const SourceSequence& s, const std::vector<std::size_t>& kept, const LocalFrame& frame) {
  PoseTrack track;
  for (const std::size_t k : kept) {
    const PoseRecord& r = s.poses[k];
    const Eigen::Matrix3d R = frame.enu_to_frame(r.geo);
    PoseSample ps;
    ps.p = frame.forward(r.geo);
    ps.q = (Eigen::Quaterniond(R) * r.q_local).normalized();
    ps.v = R * r.v_local;
    track.t_ns.push_back(r.t_ns);
    track.poses.push_back(ps);
  }
  return track;
}

PoseReach pose_reach(const ConvertOptions& opts) {
  return {static_cast<std::int64_t>(std::llround(opts.pose_tolerance_s * 1e9)),
          static_cast<std::int64_t>(std::llround(opts.max_pose_gap_s * 1e9))};
}

std::optional<PoseSample> pose_at(const PoseTrack& track, std::int64_t t, const PoseReach& reach,
                                  const std::string& sequence, std::int64_t record, std::vector<QaFinding>& qa) {
  const std::vector<std::int64_t>& ts = track.t_ns;
  if (ts.empty()) {
    qa.push_back({sequence, "no_pose", record, "no pose records; frame dropped"});
    return std::nullopt;
  }
  const auto up = std::upper_bound(ts.begin(), ts.end(), t);
  if (up == ts.begin() || (up == ts.end() && t > ts.back())) {  // outside: extrapolate a little
    const std::size_t n = up == ts.begin() ? 0 : ts.size() - 1;
    const std::int64_t dt = t - ts[n];
    if (std::abs(dt) > reach.tolerance_ns) {
      const std::string off = text::format_double(static_cast<double>(dt) * 1e-9);
      qa.push_back({sequence, "no_pose", record,
                    "image time " + std::to_string(t) + " ns is " + off + " s outside the pose range; frame dropped"});
      return std::nullopt;
    }
    PoseSample ps = track.poses[n];
    ps.p += ps.v * (static_cast<double>(dt) * 1e-9);
    return ps;
  }
  const std::size_t b = static_cast<std::size_t>(up - ts.begin());
  const std::size_t a = b - 1;
  if (ts[a] == t) return track.poses[a];
  if (ts[b] - ts[a] > reach.max_gap_ns) {
    qa.push_back({sequence, "pose_gap", record,
                  "image time falls in a " + text::format_double(static_cast<double>(ts[b] - ts[a]) * 1e-9) +
                      " s gap between poses; frame dropped"});
    return std::nullopt;
  }
  const double w = static_cast<double>(t - ts[a]) / static_cast<double>(ts[b] - ts[a]);
  return interpolate(track.poses[a], track.poses[b], w);
}

Frame frame_from_pose(const PoseSample& ps, std::int64_t t, const LocalFrame& frame) {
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
  return f;
}

namespace {

// Stream QA of a sequence's poses and images: the kept positions of each (check_stream).
std::pair<std::vector<std::size_t>, std::vector<std::size_t>> check_streams(const SourceSequence& s, double gap_factor,
                                                                            std::vector<QaFinding>& qa) {
  std::vector<std::int64_t> pt, it, pr, ir;
  for (const auto& p : s.poses) {
    pt.push_back(p.t_ns);
    pr.push_back(p.record);
  }
  for (const auto& im : s.images) {
    it.push_back(im.t_ns);
    ir.push_back(im.record);
  }
  auto pk = check_stream(pt, pr, s.name, "poses", gap_factor, qa);
  auto ik = check_stream(it, ir, s.name, "images", gap_factor, qa);
  return {std::move(pk), std::move(ik)};
}

}  // namespace

Frames interpolate_frames(const std::vector<SourceSequence>& seqs, const LocalFrame& frame, const ConvertOptions& opts,
                          std::vector<QaFinding>& qa) {
  Frames out;
  const PoseReach reach = pose_reach(opts);
  for (std::size_t si = 0; si < seqs.size(); ++si) {
    const SourceSequence& s = seqs[si];
    for (QaFinding q : s.qa) {  // readers quote file content: escape it for terminal and JSON
      q.detail = text::printable(q.detail);
      qa.push_back(std::move(q));
    }
    const auto [pose_kept, image_kept] = check_streams(s, opts.gap_factor, qa);
    const PoseTrack track = project_poses(s, pose_kept, frame);
    for (const std::size_t k : image_kept) {
      const ImageRecord& im = s.images[k];
      const std::optional<PoseSample> ps = pose_at(track, im.t_ns, reach, s.name, im.record, qa);
      if (ps) out.pending.push_back({si, frame_from_pose(*ps, im.t_ns, frame), im.file, im.record, im.video_frame});
    }
    Sequence seq;
    seq.info.name = s.name;
    seq.info.env = s.env;
    seq.info.source = s.source;
    out.sequences.push_back(std::move(seq));
  }
  return out;
}

void check_strict(const ConvertOptions& opts, const std::vector<QaFinding>& qa) {
  if (!opts.strict || qa.empty()) return;
  throw DataError(std::to_string(qa.size()) + " QA finding(s) with strict = true; first: " + qa.front().sequence +
                  ": " + qa.front().kind + ": " + qa.front().detail);
}

void place_frames(Frames& frames, const std::vector<char>& failed, const std::vector<SourceSequence>& seqs,
                  const ConvertOptions& opts) {
  for (std::size_t i = 0; i < frames.pending.size(); ++i) {
    if (failed[i]) continue;
    Sequence& s = frames.sequences[frames.pending[i].seq];
    frames.pending[i].frame.index = static_cast<std::int64_t>(s.frames.size());
    s.frames.push_back(std::move(frames.pending[i].frame));
  }
  for (std::size_t si = 0; si < frames.sequences.size(); ++si) {
    SequenceInfo& info = frames.sequences[si].info;
    info.frames = static_cast<std::int64_t>(frames.sequences[si].frames.size());
    if (opts.images != "copy") info.image_root = fs::absolute(seqs[si].image_root).lexically_normal().string();
  }
}

Manifest make_manifest(const std::string& source_kind, const ConvertOptions& opts, const GeoPoint& origin,
                       const std::vector<Sequence>& sequences, std::vector<QaFinding> qa, std::string provenance_json) {
  const bool copy = opts.images == "copy";
  Manifest m;
  m.source_kind = source_kind;
  m.frame = opts.frame;
  m.origin = origin;
  m.image_mode = opts.images;
  m.image_width = copy ? opts.width : 0;
  m.image_height = copy ? opts.height : 0;
  for (const Sequence& s : sequences) m.sequences.push_back(s.info);
  m.qa = std::move(qa);
  m.provenance_json = std::move(provenance_json);
  return m;
}

}  // namespace dgkit::convert::detail
