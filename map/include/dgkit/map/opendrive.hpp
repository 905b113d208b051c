#pragma once
// OpenDRIVE (.xodr) road networks as a RoadGraph (docs/dgraster.md#opendrive-maps): the
// reference lines (planView) are sampled, the driving lanes of each side of each road become
// one graph way (centred on those lanes, as wide as they are), and road and junction links
// join the ways so that routes cross junctions. No pugixml types here: the reader lives in
// src/opendrive.cpp, the reference-line geometry in src/opendrive_geometry.cpp.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "dgkit/map/graph.hpp"

namespace dgkit::map {

// Reads an OpenDRIVE file and builds the graph of its driving lanes. With a <geoReference>
// (and without MapOptions::file_frame) every point goes file x/y -> WGS84 (PROJ, core's
// GeoReference) -> frame; without one the file's own inertial frame (x east, y north, m) is
// the frame, `frame` is not used and stats.file_frame is set. Throws DataError naming the file,
// the line and the element ("road 12: geometry 3: paramPoly3 without pRange").
RoadGraph read_opendrive(const std::filesystem::path& file, const LocalFrame& frame, const MapOptions& opts = {});

// Lane types that are road surface (driving and the ramps and lanes that behave like it):
// driving, bidirectional, entry, exit, onRamp, offRamp, connectingRamp, mwyEntry, mwyExit.
// Everything else (sidewalk, border, shoulder, parking, median, biking, curb, bus, none, ...)
// is not drawn and not routed.
bool is_driving_lane_type(std::string_view type);

namespace opendrive {

// a + b ds + c ds^2 + d ds^3 with ds = s - s0 (widths, lane offsets, poly3).
struct Cubic {
  double s0 = 0.0, a = 0.0, b = 0.0, c = 0.0, d = 0.0;
  double operator()(double s) const {
    const double t = s - s0;
    return a + t * (b + t * (c + t * d));
  }
};

struct RefPoint {
  double x = 0.0, y = 0.0;  // m, file inertial frame
  double hdg = 0.0;         // rad, counter-clockwise from x
};

// One <geometry> of a planView.
struct PlanGeometry {
  enum class Kind : std::uint8_t { kLine, kArc, kSpiral, kPoly3, kParamPoly3 };
  Kind kind = Kind::kLine;
  double s = 0.0, x = 0.0, y = 0.0, hdg = 0.0, length = 0.0;
  double curvature = 0.0;                   // arc (1/m, positive = left)
  double curv_start = 0.0, curv_end = 0.0;  // spiral: curvature linear in s
  double u[4] = {0, 0, 0, 0};               // paramPoly3: aU..dU (poly3: u = p)
  double v[4] = {0, 0, 0, 0};               // paramPoly3: aV..dV; poly3: a..d
  bool normalized = true;                   // paramPoly3: pRange normalized (p in [0,1]) or arcLength
  // Filled by prepare(): the parameter at the end (poly3: the u whose arc length is `length`;
  // paramPoly3: 1 or length) and the arc length at n equally spaced parameters.
  double p_end = 0.0;
  std::vector<double> arc;
};

// Builds what evaluate() needs for poly3/paramPoly3 (a no-op for the others). Returns an error
// ("" when usable): a non-positive length, a curve of zero length.
std::string prepare(PlanGeometry& g);

// The point and heading at ds (0..length) along g. Spirals are integrated numerically
// (Gauss-Legendre, error < 1e-9 m); poly3 and paramPoly3 are parameterised by arc length
// (paramPoly3 with pRange arcLength whose own arc length differs from `length` is rescaled so
// that ds = length is its end, p = length).
RefPoint evaluate(const PlanGeometry& g, double ds);

}  // namespace opendrive

}  // namespace dgkit::map
