// The one translation unit that sees PCL: the map point cloud, its kd-trees, and ICP
// (pcl::IterativeClosestPoint) of tracks onto it: point-to-line in 2d (PCL's point-to-plane
// Levenberg-Marquardt estimation restricted to x, y, yaw by WarpPointRigid3D, with the line
// normals in the plane), point-to-point SVD in 3d.
#include <pcl/console/print.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_representation.h>
#include <pcl/point_types.h>
#include <pcl/registration/icp.h>
#include <pcl/registration/transformation_estimation_point_to_plane.h>
#include <pcl/registration/warp_point_rigid_3d.h>
#include <pcl/search/kdtree.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "dgkit/align/map.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/rasterize/map.hpp"

namespace dgkit::align {

namespace {

// x y z; normal = the unit normal of the line in the plane, left of the direction of travel (map
// points), or left of the heading (poses, lanes right/left; else 0).
using Pt = pcl::PointNormal;
using Cloud = pcl::PointCloud<Pt>;
constexpr double kDeg = 180.0 / std::numbers::pi;

// What the kd-tree of the ICP compares: x, y (2d), x, y, z (3d), or x, y plus the normal (so the
// direction of travel) scaled by the heading weight (lanes right/left, 2d).
class Representation : public pcl::PointRepresentation<Pt> {
 public:
  Representation(int dims, float heading_weight) : w_(heading_weight) { nr_dimensions_ = dims; }
  void copyToFloatArray(const Pt& p, float* out) const override {
    out[0] = p.x;
    out[1] = p.y;
    if (nr_dimensions_ == 3) out[2] = p.z;
    if (nr_dimensions_ == 4) {
      out[2] = w_ * p.normal_x;
      out[3] = w_ * p.normal_y;
    }
  }

 private:
  float w_;
};

// ICP that tells how many iterations it ran.
class Icp : public pcl::IterativeClosestPoint<Pt, Pt> {
 public:
  int iterations() const { return nr_iterations_; }
  std::string state() {
    using C = pcl::registration::DefaultConvergenceCriteria<float>;
    switch (getConvergeCriteria()->getConvergenceState()) {
      case C::CONVERGENCE_CRITERIA_NOT_CONVERGED: return "not converged";
      case C::CONVERGENCE_CRITERIA_ITERATIONS: return "stopped at the iteration limit";
      case C::CONVERGENCE_CRITERIA_TRANSFORM: return "converged (transformation change below epsilon)";
      case C::CONVERGENCE_CRITERIA_ABS_MSE: return "converged (fitness below epsilon)";
      case C::CONVERGENCE_CRITERIA_REL_MSE: return "converged (relative fitness change below epsilon)";
      case C::CONVERGENCE_CRITERIA_NO_CORRESPONDENCES: return "no correspondences within the distance";
      case C::CONVERGENCE_CRITERIA_FAILURE_AFTER_MAX_ITERATIONS: return "not converged within the iterations";
    }
    return "unknown";
  }
};

struct Segment {
  Eigen::Vector2d a, b;
};

double segment_distance(const Eigen::Vector2d& p, const Segment& s) {
  const Eigen::Vector2d d = s.b - s.a;
  const double l2 = d.squaredNorm();
  const double t = l2 > 0 ? std::clamp((p - s.a).dot(d) / l2, 0.0, 1.0) : 0.0;
  return (s.a + t * d - p).norm();
}

bool box_touches(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& lo,
                 const Eigen::Vector2d& hi) {
  return std::max(a.x(), b.x()) >= lo.x() && std::min(a.x(), b.x()) <= hi.x() && std::max(a.y(), b.y()) >= lo.y() &&
         std::min(a.y(), b.y()) <= hi.y();
}

// Rigid transform x' = R x + t in frame coordinates from a transform of coordinates centred at c.
Transform uncentre(const Eigen::Matrix4f& m, const Eigen::Vector3d& c, MapMode mode) {
  Transform t;
  if (mode == MapMode::k2d) {
    const double yaw = std::atan2(static_cast<double>(m(1, 0)), static_cast<double>(m(0, 0)));
    t.rotation = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Eigen::Vector3d tc(m(0, 3), m(1, 3), 0.0);
    t.translation = tc + c - t.rotation * c;
  } else {
    const Eigen::Matrix3d r = m.block<3, 3>(0, 0).cast<double>();
    t.rotation = Eigen::Quaterniond(r).normalized().toRotationMatrix();
    t.translation = m.block<3, 1>(0, 3).cast<double>() + c - t.rotation * c;
  }
  return t;
}

Eigen::Matrix4f centre(const Transform& t, const Eigen::Vector3d& c) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<3, 3>(0, 0) = t.rotation;
  m.block<3, 1>(0, 3) = t.rotation * c + t.translation - c;
  return m.cast<float>();
}

double rotation_deg(const Transform& t) { return Eigen::AngleAxisd(t.rotation).angle() * kDeg; }

}  // namespace

struct MapTarget::Impl {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // subtracted from every cloud (z = 0)
  Cloud::Ptr cloud{new Cloud};                       // map samples, centred
  std::vector<std::uint32_t> segment_of;             // per sample
  std::vector<Segment> segments;                     // frame coordinates
  pcl::search::KdTree<Pt>::Ptr icp_tree{new pcl::search::KdTree<Pt>};
  pcl::PointCloud<pcl::PointXYZ>::Ptr xy{new pcl::PointCloud<pcl::PointXYZ>};  // samples, z = 0
  pcl::KdTreeFLANN<pcl::PointXYZ> xy_tree;
  bool directed = false;
};

MapTarget::MapTarget(const rasterize::RoadGraph& g, const MapAlignOptions& o, Eigen::Vector2d lo, Eigen::Vector2d hi)
    : impl_(std::make_unique<Impl>()), opts_(o) {
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);  // refusals are ours to report
  Impl& m = *impl_;
  m.centre = {0.5 * (lo.x() + hi.x()), 0.5 * (lo.y() + hi.y()), 0.0};
  m.directed = o.lanes != LaneMode::kCentre && o.mode == MapMode::k2d;
  const auto add_line = [&](Eigen::Vector2d a, Eigen::Vector2d b, const Eigen::Vector2d& dir) {
    const double len = (b - a).norm();
    if (len <= 0.0) return;
    const auto seg = static_cast<std::uint32_t>(m.segments.size());
    m.segments.push_back({a, b});
    const int n = std::max(1, static_cast<int>(std::ceil(len / o.sample_m)));
    for (int i = 0; i <= n; ++i) {
      const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(i) / n) - m.centre.head<2>();
      Pt q;
      q.x = static_cast<float>(p.x());
      q.y = static_cast<float>(p.y());
      q.z = 0.0f;
      q.normal_x = static_cast<float>(-dir.y());
      q.normal_y = static_cast<float>(dir.x());
      q.normal_z = 0.0f;
      m.cloud->push_back(q);
      m.xy->push_back(pcl::PointXYZ(q.x, q.y, 0.0f));
      m.segment_of.push_back(seg);
    }
  };
  for (const auto& w : g.ways) {
    for (std::size_t i = 0; i + 1 < w.nodes.size(); ++i) {
      const Eigen::Vector2d a(g.nodes[w.nodes[i]].x, g.nodes[w.nodes[i]].y);
      const Eigen::Vector2d b(g.nodes[w.nodes[i + 1]].x, g.nodes[w.nodes[i + 1]].y);
      if (!box_touches(a, b, lo, hi) || (b - a).norm() <= 0.0) continue;
      const Eigen::Vector2d d = (b - a).normalized();
      const Eigen::Vector2d left(-d.y(), d.x());
      if (o.lanes == LaneMode::kCentre) {
        add_line(a, b, d);
      } else if (w.direction == rasterize::Direction::kForward) {
        add_line(a, b, d);
      } else if (w.direction == rasterize::Direction::kBackward) {
        add_line(b, a, -d);
      } else {
        // Forward traffic keeps to the driving side of the way, backward traffic to the other.
        const double off = 0.25 * w.width_m * (o.lanes == LaneMode::kRight ? -1.0 : 1.0);
        add_line(a + off * left, b + off * left, d);
        add_line(b - off * left, a - off * left, -d);
      }
    }
  }
  if (m.cloud->empty())
    throw DataError("no road of the map lies within the area of the poses (" + std::to_string(hi.x() - lo.x()) + " x " +
                    std::to_string(hi.y() - lo.y()) + " m around them): is it the right map?");
  const int dims = o.mode == MapMode::k3d ? 3 : (m.directed ? 4 : 2);
  m.icp_tree->setPointRepresentation(std::make_shared<Representation>(dims, static_cast<float>(o.heading_weight)));
  m.icp_tree->setInputCloud(m.cloud);
  m.xy_tree.setInputCloud(m.xy);
}

MapTarget::~MapTarget() = default;
std::size_t MapTarget::points() const { return impl_->cloud->size(); }
std::size_t MapTarget::segments() const { return impl_->segments.size(); }

double MapTarget::distance(const Eigen::Vector2d& p) const {
  const Impl& m = *impl_;
  const Eigen::Vector2d c = p - m.centre.head<2>();
  const pcl::PointXYZ q(static_cast<float>(c.x()), static_cast<float>(c.y()), 0.0f);
  std::vector<int> idx;
  std::vector<float> d2;
  if (m.xy_tree.nearestKSearch(q, 1, idx, d2) < 1) return std::numeric_limits<double>::infinity();
  // The nearest point of the nearest segment has a sample within sample_m / 2 of it.
  const double r = std::sqrt(static_cast<double>(d2[0])) + opts_.sample_m + 1e-3;
  m.xy_tree.radiusSearch(q, r, idx, d2);
  double best = std::numeric_limits<double>::infinity();
  std::uint32_t last = UINT32_MAX;
  for (int i : idx) {
    const std::uint32_t s = m.segment_of[static_cast<std::size_t>(i)];
    if (s == last) continue;
    last = s;
    best = std::min(best, segment_distance(p, m.segments[s]));
  }
  return best;
}

DistanceStats MapTarget::stats(std::span<const Eigen::Vector3d> positions) const {
  DistanceStats s;
  s.n = positions.size();
  if (positions.empty()) return s;
  std::vector<double> d;
  d.reserve(positions.size());
  for (const auto& p : positions) d.push_back(distance(p.head<2>()));
  double sum = 0;
  std::size_t in = 0;
  for (double v : d) {
    sum += v;
    if (v <= opts_.max_corr_m) ++in;
  }
  s.mean = sum / static_cast<double>(d.size());
  s.inliers = static_cast<double>(in) / static_cast<double>(d.size());
  std::sort(d.begin(), d.end());
  // Nearest-rank percentiles.
  const auto rank = [&](double q) {
    const auto k = static_cast<std::size_t>(std::ceil(q * static_cast<double>(d.size())));
    return d[std::clamp<std::size_t>(k, 1, d.size()) - 1];
  };
  s.median = rank(0.5);
  s.p95 = rank(0.95);
  s.max = d.back();
  return s;
}

void map_box(std::span<const Eigen::Vector3d> positions, const MapAlignOptions& o, Eigen::Vector2d& lo,
             Eigen::Vector2d& hi) {
  lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  hi = -lo;
  for (const auto& p : positions) {
    lo = lo.cwiseMin(p.head<2>());
    hi = hi.cwiseMax(p.head<2>());
  }
  const double margin = std::max(200.0, 2.0 * (o.max_shift_m + o.max_corr_m));
  lo.array() -= margin;
  hi.array() += margin;
}

namespace {

struct Source {
  Cloud::Ptr cloud{new Cloud};
  std::vector<std::size_t> pose;  // cloud point -> pose index
};

// One pose per track_step_m of path, centred on the map's centre.
Source make_source(const MapTarget::Impl& m, std::span<const Eigen::Vector3d> p, std::span<const double> yaw,
                   const std::vector<double>& s, std::size_t first, std::size_t last, const MapAlignOptions& o) {
  Source src;
  double next = -1.0;
  for (std::size_t i = first; i <= last; ++i) {
    if (s[i] < next) continue;
    next = s[i] + o.track_step_m;
    const Eigen::Vector3d c = p[i] - m.centre;
    Pt q;
    q.x = static_cast<float>(c.x());
    q.y = static_cast<float>(c.y());
    q.z = o.mode == MapMode::k3d ? static_cast<float>(c.z()) : 0.0f;
    q.normal_x = q.normal_y = q.normal_z = 0.0f;
    if (m.directed && !yaw.empty()) {
      q.normal_x = static_cast<float>(-std::sin(yaw[i]));
      q.normal_y = static_cast<float>(std::cos(yaw[i]));
    }
    src.cloud->push_back(q);
    src.pose.push_back(i);
  }
  return src;
}

// One ICP pass from guess; fills the fit's transform and how it went.
void run_icp(const MapTarget::Impl& m, const Source& src, double max_corr, const Transform& guess,
             const MapAlignOptions& o, WindowFit& fit) {
  Icp icp;
  icp.setInputSource(src.cloud);
  icp.setInputTarget(m.cloud);
  icp.setSearchMethodTarget(m.icp_tree, true);  // built once per map
  if (o.mode == MapMode::k2d) {
    auto est = std::make_shared<pcl::registration::TransformationEstimationPointToPlane<Pt, Pt>>();
    est->setWarpFunction(std::make_shared<pcl::registration::WarpPointRigid3D<Pt, Pt>>());
    icp.setTransformationEstimation(est);
  }
  icp.setMaxCorrespondenceDistance(max_corr);
  icp.setMaximumIterations(o.max_iterations);
  icp.setTransformationEpsilon(1e-9);
  icp.setEuclideanFitnessEpsilon(1e-9);
  Cloud out;
  icp.align(out, centre(guess, m.centre));
  fit.converged = icp.hasConverged();
  fit.iterations += icp.iterations();
  fit.note = icp.state();
  if (fit.converged) {
    fit.transform = uncentre(icp.getFinalTransformation(), m.centre, o.mode);
    fit.fitness = icp.getFitnessScore(max_corr * max_corr);
  }
}

std::vector<Eigen::Vector3d> apply(const Transform& t, std::span<const Eigen::Vector3d> p, std::size_t first,
                                   std::size_t last) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(last - first + 1);
  for (std::size_t i = first; i <= last; ++i) out.push_back(t.rotation * p[i] + t.translation);
  return out;
}

// A sequence's poses with the path length s at each.
struct Track {
  std::span<const Eigen::Vector3d> p;
  std::span<const double> yaw;
  std::vector<double> s;
};

constexpr std::size_t kMinPoints = 10;  // ICP needs at least this many track points

// Window w refined from the sequence transform; the sequence transform kept (fallback) when the
// window has too few poses, does not converge or fits no better.
WindowFit fit_window(const MapTarget& map, const Track& t, WindowFit w, const Transform& seq, double fine,
                     const MapAlignOptions& o) {
  const MapTarget::Impl& m = map.impl();
  w.transform = seq;
  const Source src = make_source(m, t.p, t.yaw, t.s, w.first, w.last, o);
  if (src.cloud->size() < kMinPoints) {
    w.fallback = true;
    w.note = "too few poses";
    return w;
  }
  WindowFit f = w;
  run_icp(m, src, fine, seq, o, f);
  if (!f.converged) {
    w.fallback = true;
    w.note = f.note;
    return w;
  }
  const DistanceStats with_seq = map.stats(apply(seq, t.p, w.first, w.last));
  const DistanceStats with_own = map.stats(apply(f.transform, t.p, w.first, w.last));
  if (with_own.inliers < o.min_inliers || with_own.mean > with_seq.mean) {
    w.fallback = true;
    w.note = "no better than the sequence transform";
    return w;
  }
  return f;
}

// Windows of about window_m of path, each fitted (fit_window).
std::vector<WindowFit> fit_windows(const MapTarget& map, const Track& t, const Transform& seq, double fine,
                                   const MapAlignOptions& o) {
  std::vector<WindowFit> out;
  const double total = t.s.back();
  const auto n = static_cast<std::size_t>(std::max(1.0, std::round(total / o.window_m)));
  const double len = total / static_cast<double>(n);
  std::size_t first = 0;
  for (std::size_t k = 0; k < n; ++k) {
    WindowFit w;
    w.first = first;
    w.s_from = static_cast<double>(k) * len;
    w.s_to = k + 1 == n ? total : static_cast<double>(k + 1) * len;
    std::size_t last = first;
    while (last + 1 < t.p.size() && (k + 1 == n || t.s[last + 1] < w.s_to)) ++last;
    w.last = last;
    first = last + 1;
    out.push_back(fit_window(map, t, w, seq, fine, o));
    if (first >= t.p.size()) break;
  }
  return out;
}

// The transform of window k holds at its centre, linear in between, constant beyond.
void blend(const std::vector<WindowFit>& used, const Track& t, TrackFit& r) {
  std::vector<double> mid;
  for (const auto& w : used) mid.push_back(0.5 * (w.s_from + w.s_to));
  for (std::size_t i = 0; i < t.p.size(); ++i) {
    std::size_t k = 0;
    while (k + 1 < mid.size() && mid[k + 1] <= t.s[i]) ++k;
    double wgt = 0.0;
    if (k + 1 < mid.size() && t.s[i] > mid[k]) wgt = (t.s[i] - mid[k]) / (mid[k + 1] - mid[k]);
    const Transform& a = used[k].transform;
    const Transform& b = used[std::min(k + 1, used.size() - 1)].transform;
    const Eigen::Vector3d pa = a.rotation * t.p[i] + a.translation;
    const Eigen::Vector3d pb = b.rotation * t.p[i] + b.translation;
    r.positions[i] = (1.0 - wgt) * pa + wgt * pb;
    r.rotations[i] = Eigen::Quaterniond(a.rotation).slerp(wgt, Eigen::Quaterniond(b.rotation)).normalized();
  }
}

// Why the fitted track is refused ("" when it is not): too few inliers, beyond limits, worse.
std::string refusal_of(const TrackFit& r, const MapAlignOptions& o) {
  if (r.after.inliers < o.min_inliers)
    return "not converged: after the fit only " + std::to_string(100.0 * r.after.inliers) +
           " % of the poses lie within max_corr_m = " + std::to_string(o.max_corr_m) +
           " m of a road (min_inliers = " + std::to_string(o.min_inliers) + ")";
  if (r.max_shift_m > o.max_shift_m)
    return "beyond limits: the correction moves a pose by " + std::to_string(r.max_shift_m) +
           " m (max_shift_m = " + std::to_string(o.max_shift_m) + " m)";
  if (r.rot_deg > o.max_rot_deg)
    return "beyond limits: the correction rotates by " + std::to_string(r.rot_deg) +
           " deg (max_rot_deg = " + std::to_string(o.max_rot_deg) + " deg)";
  if (r.after.mean > r.before.mean + o.min_gain_m)
    return "worse: the mean distance to the nearest road would grow from " + std::to_string(r.before.mean) + " m to " +
           std::to_string(r.after.mean) + " m";
  return {};
}

// The whole track: a coarse pass, then a fine pass from its result; false (and r.refusal) when
// the track is too short or ICP does not converge.
bool fit_sequence(const MapTarget& map, const Track& t, double fine, const MapAlignOptions& o, TrackFit& r) {
  const MapTarget::Impl& m = map.impl();
  r.sequence.first = 0;
  r.sequence.last = t.p.size() - 1;
  r.sequence.s_to = t.s.back();
  const Source all = make_source(m, t.p, t.yaw, t.s, 0, t.p.size() - 1, o);
  if (all.cloud->size() < kMinPoints) {
    r.refusal = "not converged: " + std::to_string(all.cloud->size()) + " poses " + std::to_string(o.track_step_m) +
                " m apart (at least " + std::to_string(kMinPoints) + " needed: the track is too short)";
    return false;
  }
  run_icp(m, all, o.max_corr_m, Transform{}, o, r.sequence);
  if (r.sequence.converged) run_icp(m, all, fine, r.sequence.transform, o, r.sequence);
  if (!r.sequence.converged) {
    r.refusal = "not converged: ICP " + r.sequence.note + " (max_corr_m = " + std::to_string(o.max_corr_m) +
                " m; the track's mean distance to a road is " + std::to_string(r.before.mean) + " m)";
    return false;
  }
  return true;
}

}  // namespace

TrackFit fit_track(const MapTarget& map, std::span<const Eigen::Vector3d> p, std::span<const double> yaw,
                   const MapAlignOptions& o) {
  TrackFit r;
  r.before = map.stats(p);
  r.positions.assign(p.begin(), p.end());
  r.rotations.assign(p.size(), Eigen::Quaterniond::Identity());
  r.after = r.before;
  if (p.empty()) {
    r.refusal = "not converged: the sequence has no poses";
    return r;
  }
  Track t{p, yaw, std::vector<double>(p.size(), 0.0)};
  for (std::size_t i = 1; i < p.size(); ++i) t.s[i] = t.s[i - 1] + (p[i] - p[i - 1]).head<2>().norm();
  const double fine = std::max(o.max_corr_m / 4.0, 2.0 * o.sample_m);
  if (!fit_sequence(map, t, fine, o, r)) return r;
  std::vector<WindowFit> used{r.sequence};
  if (o.window_m > 0.0 && t.s.back() > o.window_m) {
    r.windows = fit_windows(map, t, r.sequence.transform, fine, o);
    used = r.windows;
  }
  blend(used, t, r);
  r.after = map.stats(r.positions);
  for (std::size_t i = 0; i < p.size(); ++i) r.max_shift_m = std::max(r.max_shift_m, (r.positions[i] - p[i]).norm());
  for (const auto& w : used) r.rot_deg = std::max(r.rot_deg, rotation_deg(w.transform));
  r.refusal = refusal_of(r, o);
  r.gain_below_min = r.before.mean - r.after.mean < o.min_gain_m;
  return r;
}

}  // namespace dgkit::align
