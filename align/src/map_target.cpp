// MapTarget (dgkit/align/map.hpp): the map's roads sampled into a point cloud (lanes mode),
// its kd-trees (one for ICP, map_icp.cpp; one for distances), the distance of poses to the
// nearest road and its statistics.
#include <pcl/console/print.h>
#include <pcl/point_representation.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "dgkit/core/error.hpp"
#include "dgkit/map/graph.hpp"
#include "map_pcl.hpp"

namespace dgkit::align {

namespace {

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

}  // namespace

MapTarget::MapTarget(const map::RoadGraph& g, const MapAlignOptions& o, Eigen::Vector2d lo, Eigen::Vector2d hi)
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
      } else if (w.direction == map::Direction::kForward) {
        add_line(a, b, d);
      } else if (w.direction == map::Direction::kBackward) {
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

}  // namespace dgkit::align
