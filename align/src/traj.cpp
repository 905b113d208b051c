// Association, alignment and error statistics of dgkit::align (docs/dgalign.md).
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "dgkit/align/traj.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/text.hpp"

namespace dgkit::align {

namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

// The positions of poses as a 3 x n matrix without copying (column stride: one Pose).
using PositionMap = Eigen::Map<const Eigen::Matrix3Xd, 0, Eigen::OuterStride<>>;
static_assert(sizeof(Pose) % sizeof(double) == 0);
PositionMap positions(std::span<const Pose> poses, std::size_t n) {
  return PositionMap(poses.data()->p.data(), 3, static_cast<Eigen::Index>(n),
                     Eigen::OuterStride<>(static_cast<Eigen::Index>(sizeof(Pose) / sizeof(double))));
}

double angle_deg(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) { return a.angularDistance(b) * kRadToDeg; }

}  // namespace

// --- association ---------------------------------------------------------------------------

std::string AssociationOptions::check() const {
  if (!std::isfinite(t_max_diff_s) || t_max_diff_s < 0.0)
    return "t_max_diff_s = " + text::format_double(t_max_diff_s) + ": expected a time >= 0 s";
  if (!std::isfinite(t_offset_s) || std::abs(t_offset_s) > 1e9)
    return "t_offset_s = " + text::format_double(t_offset_s) + ": expected a finite time within 1e9 s";
  return {};
}

Association associate(const Trajectory& ref, const Trajectory& est, const AssociationOptions& o) {
  const std::int64_t offset = std::llround(o.t_offset_s * 1e9);
  const std::int64_t tol = std::llround(o.t_max_diff_s * 1e9);
  Association a;
  std::vector<std::int64_t> dts;
  const auto& r = ref.poses;
  std::size_t lo = 0;  // search start: times increase in both
  for (std::size_t j = 0; j < est.poses.size(); ++j) {
    const std::int64_t t = est.poses[j].t_ns + offset;
    while (lo + 1 < r.size() && r[lo + 1].t_ns <= t) ++lo;
    std::size_t best = lo;
    if (lo + 1 < r.size() && std::llabs(r[lo + 1].t_ns - t) < std::llabs(r[lo].t_ns - t)) best = lo + 1;
    const std::int64_t dt = std::llabs(r[best].t_ns - t);
    if (dt > tol) continue;
    if (!a.ref.empty() && a.ref.back() == best) {
      if (dt < dts.back()) {
        a.est.back() = j;
        dts.back() = dt;
      }
      continue;
    }
    a.ref.push_back(best);
    a.est.push_back(j);
    dts.push_back(dt);
  }
  return a;
}

// --- alignment -----------------------------------------------------------------------------

std::size_t min_pairs(Dof d) {
  switch (d) {
    case Dof::kSe3:
    case Dof::kSim3: return 3;
    case Dof::kYaw: return 2;
    case Dof::kOrigin: return 1;
  }
  return 3;
}

Eigen::Matrix4d Transform::matrix() const {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = scale * rotation;
  m.topRightCorner<3, 1>() = translation;
  return m;
}

Pose Transform::apply(const Pose& p) const {
  Pose out;
  out.t_ns = p.t_ns;
  out.p = scale * (rotation * p.p) + translation;
  out.q = Eigen::Quaterniond(rotation) * p.q;
  out.q.normalize();
  return out;
}

Transform fit(std::span<const Pose> ref, std::span<const Pose> est, Dof dof, std::size_t n) {
  if (ref.size() != est.size()) throw DataError("fit: reference and estimate differ in length");
  if (n == 0 || n > ref.size()) n = ref.size();
  if (n < min_pairs(dof))
    throw DataError("alignment " + std::string(kDofNames.name(dof)) + " needs at least " +
                    std::to_string(min_pairs(dof)) + " associated poses, got " + std::to_string(n));
  Transform t;
  if (dof == Dof::kOrigin) {
    t.rotation = (ref[0].q * est[0].q.conjugate()).normalized().toRotationMatrix();
    t.translation = ref[0].p - t.rotation * est[0].p;
    return t;
  }
  const PositionMap src = positions(est, n), dst = positions(ref, n);
  if (dof == Dof::kYaw) {
    // Dynamic-size copies: the fixed 2-D instantiation trips a GCC 12 false positive
    // (-Wstringop-overread inside Eigen's Umeyama.h).
    const Eigen::MatrixXd src2 = src.topRows(2), dst2 = dst.topRows(2);
    const Eigen::MatrixXd m = Eigen::umeyama(src2, dst2, false);
    t.rotation.topLeftCorner<2, 2>() = m.topLeftCorner<2, 2>();
    t.translation.head<2>() = m.topRightCorner<2, 1>();
    t.translation.z() = (dst.row(2) - src.row(2)).mean();
    return t;
  }
  const Eigen::Matrix4d m = Eigen::umeyama(src, dst, dof == Dof::kSim3);
  const Eigen::Matrix3d sr = m.topLeftCorner<3, 3>();
  t.scale = dof == Dof::kSim3 ? std::cbrt(sr.determinant()) : 1.0;
  if (!std::isfinite(t.scale) || t.scale <= 0.0 || !sr.allFinite())
    throw DataError("alignment " + std::string(kDofNames.name(dof)) +
                    ": the estimate's positions do not spread (all equal), "
                    "no scale can be fitted");
  t.rotation = sr / t.scale;
  t.translation = m.topRightCorner<3, 1>();
  return t;
}

// --- errors --------------------------------------------------------------------------------

Stats stats_of(std::vector<double> v) {
  Stats s;
  s.n = v.size();
  if (v.empty()) return s;
  double sum = 0.0, sq = 0.0;
  for (double x : v) {
    sum += x;
    sq += x * x;
  }
  const double n = static_cast<double>(v.size());
  s.mean = sum / n;
  s.rmse = std::sqrt(sq / n);
  double var = 0.0;
  for (double x : v) var += (x - s.mean) * (x - s.mean);
  s.std = std::sqrt(var / n);
  std::sort(v.begin(), v.end());
  s.min = v.front();
  s.max = v.back();
  const std::size_t h = v.size() / 2;
  s.median = v.size() % 2 == 1 ? v[h] : 0.5 * (v[h - 1] + v[h]);
  return s;
}

Errors ape(std::span<const Pose> ref, std::span<const Pose> est) {
  Errors e;
  for (std::size_t i = 0; i < ref.size() && i < est.size(); ++i) {
    e.trans.push_back((ref[i].p - est[i].p).norm());
    e.rot_deg.push_back(angle_deg(ref[i].q, est[i].q));
  }
  e.trans_stats = stats_of(e.trans);
  e.rot_stats = stats_of(e.rot_deg);
  return e;
}

std::string RpeOptions::check() const {
  if (unit == DeltaUnit::kFrames && (!(delta >= 1.0) || delta != std::floor(delta) || delta > 1e9))
    return "delta = " + text::format_double(delta) + ": expected a whole number of frames >= 1";
  if (unit == DeltaUnit::kMetres && (!std::isfinite(delta) || delta <= 0.0))
    return "delta = " + text::format_double(delta) + ": expected a distance > 0 m";
  if (!(rel_delta_tol >= 0.0 && rel_delta_tol <= 10.0))
    return "rel_delta_tol = " + text::format_double(rel_delta_tol) + ": expected a relative tolerance in [0, 10]";
  return {};
}

namespace {

using Pairs = std::vector<std::pair<std::size_t, std::size_t>>;

Pairs pairs_by_index(std::size_t n, std::size_t d, bool all_pairs) {
  Pairs ids;
  for (std::size_t i = 0; i + d < n; i += all_pairs ? 1 : d) ids.emplace_back(i, i + d);
  return ids;
}

// evo's consecutive rule: the path accumulated since the last kept pose, pose by pose.
Pairs pairs_by_path(std::span<const Pose> poses, double delta) {
  std::vector<std::size_t> kept;
  double path = 0.0;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    if (i > 0) path += (poses[i].p - poses[i - 1].p).norm();
    if (path >= delta) {
      kept.push_back(i);
      path = 0.0;
    }
  }
  Pairs ids;
  for (std::size_t k = 1; k < kept.size(); ++k) ids.emplace_back(kept[k - 1], kept[k]);
  return ids;
}

// evo's all-pairs rule: for each i the j > i whose path from i is nearest delta (the first of
// equals), within tol.
Pairs all_pairs_by_path(std::span<const Pose> poses, double delta, double tol) {
  const std::size_t n = poses.size();
  std::vector<double> acc(n, 0.0);
  for (std::size_t i = 1; i < n; ++i) acc[i] = acc[i - 1] + (poses[i].p - poses[i - 1].p).norm();
  Pairs ids;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    std::size_t best = i + 1;
    double best_err = std::abs(acc[i + 1] - acc[i] - delta);
    for (std::size_t j = i + 2; j < n; ++j) {
      const double err = std::abs(acc[j] - acc[i] - delta);
      if (err < best_err) best = j, best_err = err;
      if (acc[j] - acc[i] > delta + best_err) break;  // the path only grows: nothing nearer
    }
    if (best_err <= tol) ids.emplace_back(i, best);
  }
  return ids;
}

}  // namespace

std::vector<std::pair<std::size_t, std::size_t>> rpe_pairs(std::span<const Pose> ref, std::span<const Pose> est,
                                                           const RpeOptions& o) {
  const std::size_t n = std::min(ref.size(), est.size());
  if (o.unit == DeltaUnit::kFrames) return pairs_by_index(n, static_cast<std::size_t>(o.delta), o.all_pairs);
  const auto poses = (o.pairs_from_reference ? ref : est).first(n);
  return o.all_pairs ? all_pairs_by_path(poses, o.delta, o.rel_delta_tol * o.delta) : pairs_by_path(poses, o.delta);
}

Errors rpe(std::span<const Pose> ref, std::span<const Pose> est, const RpeOptions& o) {
  const auto ids = rpe_pairs(ref, est, o);
  Errors e;
  for (const auto& [i, j] : ids) {
    const Eigen::Quaterniond qr = ref[i].q.conjugate() * ref[j].q;
    const Eigen::Vector3d pr = ref[i].q.conjugate() * (ref[j].p - ref[i].p);
    const Eigen::Quaterniond qe = est[i].q.conjugate() * est[j].q;
    const Eigen::Vector3d pe = est[i].q.conjugate() * (est[j].p - est[i].p);
    // E = rel_ref^-1 rel_est: translation rel_ref.q^-1 (pe - pr), rotation qr^-1 qe.
    e.trans.push_back((qr.conjugate() * (pe - pr)).norm());
    e.rot_deg.push_back(angle_deg(qr, qe));
  }
  e.trans_stats = stats_of(e.trans);
  e.rot_stats = stats_of(e.rot_deg);
  return e;
}

// --- the whole computation -----------------------------------------------------------------

std::string TrajOptions::check() const {
  if (std::string e = assoc.check(); !e.empty()) return "assoc." + e;
  if (n_align < 0) return "n_align = " + std::to_string(n_align) + ": expected a count >= 0 (0: all)";
  if (std::string e = rpe.check(); !e.empty()) return "rpe." + e;
  return {};
}

TrajReport evaluate(const Trajectory& ref, const Trajectory& est, const TrajOptions& o) {
  throw_if_invalid(o.check());
  TrajReport r;
  r.ref_poses = ref.poses.size();
  r.est_poses = est.poses.size();
  const Association a = associate(ref, est, o.assoc);
  r.pairs = a.size();
  r.association = a;
  if (r.pairs == 0)
    throw DataError("no estimate pose of '" + est.source + "' lies within " +
                    text::format_double(o.assoc.t_max_diff_s) + " s of a reference pose of '" + ref.source +
                    "' (times: reference " + text::format_double(static_cast<double>(ref.poses.front().t_ns) * 1e-9) +
                    ".." + text::format_double(static_cast<double>(ref.poses.back().t_ns) * 1e-9) + " s, estimate " +
                    text::format_double(static_cast<double>(est.poses.front().t_ns) * 1e-9) + ".." +
                    text::format_double(static_cast<double>(est.poses.back().t_ns) * 1e-9) +
                    " s; see t_offset_s and t_max_diff_s)");
  std::vector<Pose> rp, ep;
  rp.reserve(r.pairs);
  ep.reserve(r.pairs);
  const std::int64_t offset = std::llround(o.assoc.t_offset_s * 1e9);
  for (std::size_t k = 0; k < r.pairs; ++k) {
    rp.push_back(ref.poses[a.ref[k]]);
    ep.push_back(est.poses[a.est[k]]);
    r.max_abs_dt_s =
        std::max(r.max_abs_dt_s, std::abs(static_cast<double>(rp.back().t_ns - ep.back().t_ns - offset)) * 1e-9);
  }
  const auto n = static_cast<std::size_t>(o.n_align);
  r.aligned_on = o.dof == Dof::kOrigin ? 1 : (n == 0 || n > r.pairs ? r.pairs : n);
  r.transform = fit(rp, ep, o.dof, n);
  for (auto& p : ep) p = r.transform.apply(p);
  r.ape = ape(rp, ep);
  r.rpe = rpe(rp, ep, o.rpe);
  return r;
}

}  // namespace dgkit::align
