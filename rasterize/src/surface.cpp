// CGAL road surface: exact union of buffered ways and constrained Delaunay triangulation.
// The only translation unit that includes CGAL (slow to compile: keep it that way).
#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_set_2.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>

#include <cmath>
#include <list>

#include "dgkit/rasterize/surface.hpp"

namespace dgkit::rasterize {

namespace {

using EK = CGAL::Exact_predicates_exact_constructions_kernel;
using Polygon = CGAL::Polygon_2<EK>;
using PolygonWithHoles = CGAL::Polygon_with_holes_2<EK>;
using PolygonSet = CGAL::Polygon_set_2<EK>;

using IK = CGAL::Exact_predicates_inexact_constructions_kernel;
struct FaceInfo {
  int nesting = -1;
  bool inside() const { return nesting % 2 == 1; }
};
using Vb = CGAL::Triangulation_vertex_base_2<IK>;
using Fbi = CGAL::Triangulation_face_base_with_info_2<FaceInfo, IK>;
using Fb = CGAL::Constrained_triangulation_face_base_2<IK, Fbi>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using CDT = CGAL::Constrained_Delaunay_triangulation_2<IK, Tds, CGAL::Exact_predicates_tag>;

// CGAL's polygon_triangulation example: flood the faces, nesting level +1 across a constraint.
void mark_domains(CDT& cdt) {
  for (auto f = cdt.all_faces_begin(); f != cdt.all_faces_end(); ++f) f->info().nesting = -1;
  std::list<CDT::Edge> border;
  const auto flood = [&](CDT::Face_handle start, int index) {
    if (start->info().nesting != -1) return;
    std::list<CDT::Face_handle> queue{start};
    while (!queue.empty()) {
      CDT::Face_handle fh = queue.front();
      queue.pop_front();
      if (fh->info().nesting != -1) continue;
      fh->info().nesting = index;
      for (int i = 0; i < 3; ++i) {
        CDT::Edge e(fh, i);
        CDT::Face_handle n = fh->neighbor(i);
        if (n->info().nesting == -1) {
          if (cdt.is_constrained(e)) border.push_back(e);
          else queue.push_back(n);
        }
      }
    }
  };
  flood(cdt.infinite_face(), 0);
  while (!border.empty()) {
    CDT::Edge e = border.front();
    border.pop_front();
    CDT::Face_handle n = e.first->neighbor(e.second);
    if (n->info().nesting == -1) flood(n, e.first->info().nesting + 1);
  }
}

Polygon to_polygon(const std::vector<Vec2>& pts) {
  Polygon p;
  for (const auto& v : pts) p.push_back(EK::Point_2(v.x, v.y));
  if (p.is_clockwise_oriented()) p.reverse_orientation();
  return p;
}

Vec2 to_vec(const EK::Point_2& p) { return {CGAL::to_double(p.x()), CGAL::to_double(p.y())}; }

}  // namespace

std::vector<std::vector<Vec2>> buffer_polyline(const std::vector<Vec2>& line, double hw,
                                               const SurfaceOptions& opts) {
  std::vector<std::vector<Vec2>> out;
  const auto disc = [&](Vec2 c, double phase) {
    std::vector<Vec2> d;
    for (int k = 0; k < opts.disc_sides; ++k) {
      const double a = phase + 2 * M_PI * (k + 0.5) / opts.disc_sides;
      d.push_back({c.x + hw * std::cos(a), c.y + hw * std::sin(a)});
    }
    out.push_back(std::move(d));
  };
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    const Vec2 a = line[i], b = line[i + 1];
    const double dx = b.x - a.x, dy = b.y - a.y, l = std::hypot(dx, dy);
    if (l < 1e-6) continue;
    const double nx = -dy / l * hw, ny = dx / l * hw;
    out.push_back({{a.x - nx, a.y - ny}, {b.x - nx, b.y - ny}, {b.x + nx, b.y + ny}, {a.x + nx, a.y + ny}});
  }
  for (std::size_t i = 0; i < line.size(); ++i) {
    bool need = i == 0 || i + 1 == line.size();
    if (!need) {
      const double h0 = std::atan2(line[i].y - line[i - 1].y, line[i].x - line[i - 1].x);
      const double h1 = std::atan2(line[i + 1].y - line[i].y, line[i + 1].x - line[i].x);
      double d = std::remainder(h1 - h0, 2 * M_PI);
      need = std::abs(d) > opts.bend_rad;
    }
    if (need) disc(line[i], 0.0);
  }
  return out;
}

RoadSurface build_road_surface(const RoadGraph& g, const SurfaceOptions& opts) {
  RoadSurface s;
  std::vector<Polygon> polys;
  for (const auto& w : g.ways) {
    std::vector<Vec2> line;
    for (auto n : w.nodes) line.push_back(g.nodes[n]);
    for (const auto& p : buffer_polyline(line, 0.5 * w.width_m, opts)) polys.push_back(to_polygon(p));
  }
  s.input_polygons = polys.size();
  if (polys.empty()) return s;
  PolygonSet set;
  set.join(polys.begin(), polys.end());
  std::vector<PolygonWithHoles> pwhs;
  set.polygons_with_holes(std::back_inserter(pwhs));

  CDT cdt;
  const auto add_ring = [&](const Polygon& ring) {
    std::vector<IK::Point_2> pts;
    for (auto v = ring.vertices_begin(); v != ring.vertices_end(); ++v) {
      const Vec2 p = to_vec(*v);
      pts.emplace_back(p.x, p.y);
    }
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const auto& a = pts[i];
      const auto& b = pts[(i + 1) % pts.size()];
      s.boundary.push_back({{a.x(), a.y()}, {b.x(), b.y()}});
      if (a != b) cdt.insert_constraint(a, b);
    }
  };
  for (const auto& pwh : pwhs) {
    ++s.polygons;
    add_ring(pwh.outer_boundary());
    for (auto h = pwh.holes_begin(); h != pwh.holes_end(); ++h) {
      ++s.holes;
      add_ring(*h);
    }
  }
  mark_domains(cdt);
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    if (!f->info().inside()) continue;
    const auto& a = f->vertex(0)->point();
    const auto& b = f->vertex(1)->point();
    const auto& c = f->vertex(2)->point();
    s.triangles.push_back({{a.x(), a.y()}, {b.x(), b.y()}, {c.x(), c.y()}});
  }
  return s;
}

RoadSurface tile_surface(const RoadSurface& s, int nx, int ny, double dx, double dy) {
  RoadSurface out;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const double ox = i * dx, oy = j * dy;
      const auto sh = [&](Vec2 p) { return Vec2{p.x + ox, p.y + oy}; };
      for (const auto& t : s.triangles) out.triangles.push_back({sh(t.a), sh(t.b), sh(t.c)});
      for (const auto& e : s.boundary) out.boundary.push_back({sh(e.a), sh(e.b)});
      out.polygons += s.polygons;
      out.holes += s.holes;
      out.input_polygons += s.input_polygons;
    }
  return out;
}

}  // namespace dgkit::rasterize
