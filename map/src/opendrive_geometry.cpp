// OpenDRIVE reference-line geometry: closed forms for lines and arcs, Gauss-Legendre
// quadrature for spirals (heading quadratic in s) and for the arc length of cubic curves.
#include <algorithm>
#include <cmath>

#include "dgkit/map/opendrive.hpp"

namespace dgkit::map::opendrive {

namespace {

// 10-point Gauss-Legendre nodes and weights on [-1, 1] (exact for polynomials of degree 19).
constexpr double kNodes[5] = {0.1488743389816312, 0.4333953941292472, 0.6794095682990244, 0.8650633666889845,
                              0.9739065285171717};
constexpr double kWeights[5] = {0.2955242247147529, 0.2692667193099963, 0.2190863625159820, 0.1494513491505806,
                                0.0666713443086881};

template <class F>
double gauss(F&& f, double a, double b) {
  const double h = 0.5 * (b - a), m = 0.5 * (a + b);
  double sum = 0.0;
  for (int i = 0; i < 5; ++i) sum += kWeights[i] * (f(m - h * kNodes[i]) + f(m + h * kNodes[i]));
  return sum * h;
}

double cubic(const double* k, double p) { return k[0] + p * (k[1] + p * (k[2] + p * k[3])); }
double dcubic(const double* k, double p) { return k[1] + p * (2.0 * k[2] + p * 3.0 * k[3]); }

double speed(const PlanGeometry& g, double p) { return std::hypot(dcubic(g.u, p), dcubic(g.v, p)); }

// Arc length of the cubic curve over [a, b]: pieces of at most 0.05 of the parameter range.
double arc_length(const PlanGeometry& g, double a, double b, double range) {
  const int n = std::max(1, static_cast<int>(std::ceil(std::abs(b - a) / (0.05 * range))));
  double sum = 0.0;
  for (int i = 0; i < n; ++i)
    sum += gauss([&](double p) { return speed(g, p); }, a + (b - a) * i / n, a + (b - a) * (i + 1) / n);
  return sum;
}

RefPoint place(const PlanGeometry& g, double lx, double ly, double lh) {
  const double c = std::cos(g.hdg), s = std::sin(g.hdg);
  return {g.x + c * lx - s * ly, g.y + s * lx + c * ly, g.hdg + lh};
}

}  // namespace

std::string prepare(PlanGeometry& g) {
  if (!(g.length > 0.0) || !std::isfinite(g.length)) return "length must be a positive number";
  if (g.kind != PlanGeometry::Kind::kPoly3 && g.kind != PlanGeometry::Kind::kParamPoly3) return {};
  if (g.kind == PlanGeometry::Kind::kPoly3) {
    g.u[0] = 0.0, g.u[1] = 1.0, g.u[2] = g.u[3] = 0.0;
    double p = g.length;  // arc length >= u: the end u is at most length; Newton from there
    for (int it = 0; it < 50; ++it) {
      const double step = (arc_length(g, 0.0, p, g.length) - g.length) / speed(g, p);
      p -= step;
      if (std::abs(step) < 1e-12 * g.length) break;
    }
    if (!(p > 0.0)) return "poly3 does not reach its length";
    g.p_end = p;
  } else {
    g.p_end = g.normalized ? 1.0 : g.length;
  }
  const int n = std::max(16, static_cast<int>(std::ceil(g.length / 0.5)));
  g.arc.assign(n + 1, 0.0);
  for (int i = 0; i < n; ++i)
    g.arc[i + 1] = g.arc[i] + arc_length(g, g.p_end * i / n, g.p_end * (i + 1) / n, g.p_end / n * 20.0);
  if (!(g.arc.back() > 1e-9)) return "curve has zero length";
  return {};
}

RefPoint evaluate(const PlanGeometry& g, double ds) {
  ds = std::clamp(ds, 0.0, g.length);
  switch (g.kind) {
    case PlanGeometry::Kind::kLine: return place(g, ds, 0.0, 0.0);
    case PlanGeometry::Kind::kArc: {
      const double k = g.curvature;
      if (std::abs(k) < 1e-12) return place(g, ds, 0.0, 0.0);
      const double a = k * ds;
      return place(g, std::sin(a) / k, (1.0 - std::cos(a)) / k, a);
    }
    case PlanGeometry::Kind::kSpiral: {
      const double k0 = g.curv_start, c = (g.curv_end - g.curv_start) / g.length;
      const auto theta = [&](double t) { return t * (k0 + 0.5 * c * t); };
      // Pieces over which the heading turns at most 0.5 rad: 10-point quadrature is then
      // exact to round-off.
      const double kmax = std::max({std::abs(g.curv_start), std::abs(g.curv_end), 1e-9});
      const int n = std::max(1, static_cast<int>(std::ceil(ds * kmax / 0.5)));
      double lx = 0.0, ly = 0.0;
      for (int i = 0; i < n; ++i) {
        const double a = ds * i / n, b = ds * (i + 1) / n;
        lx += gauss([&](double t) { return std::cos(theta(t)); }, a, b);
        ly += gauss([&](double t) { return std::sin(theta(t)); }, a, b);
      }
      return place(g, lx, ly, theta(ds));
    }
    case PlanGeometry::Kind::kPoly3:
    case PlanGeometry::Kind::kParamPoly3: {
      const int n = static_cast<int>(g.arc.size()) - 1;
      const double target = ds * g.arc.back() / g.length;
      const auto it = std::upper_bound(g.arc.begin(), g.arc.end(), target);
      const int i = std::clamp(static_cast<int>(it - g.arc.begin()) - 1, 0, n - 1);
      const double p0 = g.p_end * i / n, p1 = g.p_end * (i + 1) / n;
      double p = p0 + (p1 - p0) * (target - g.arc[i]) / std::max(g.arc[i + 1] - g.arc[i], 1e-300);
      for (int k = 0; k < 20; ++k) {
        const double sp = speed(g, p);
        if (!(sp > 1e-12)) break;
        const double step = (g.arc[i] + arc_length(g, p0, p, p1 - p0) - target) / sp;
        p = std::clamp(p - step, p0, p1);
        if (std::abs(step) < 1e-13 * (1.0 + g.length)) break;
      }
      return place(g, cubic(g.u, p), cubic(g.v, p), std::atan2(dcubic(g.v, p), dcubic(g.u, p)));
    }
  }
  return place(g, ds, 0.0, 0.0);
}

}  // namespace dgkit::map::opendrive
