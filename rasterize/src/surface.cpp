// CGAL road surface: exact union of buffered ways and constrained Delaunay triangulation.
// The only translation unit that includes CGAL (slow to compile: keep it that way).
#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_set_2.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>

#include <algorithm>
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
          if (cdt.is_constrained(e))
            border.push_back(e);
          else
            queue.push_back(n);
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

namespace {

PolygonSet union_of(const std::vector<std::vector<Vec2>>& polygons) {
  std::vector<Polygon> polys;
  polys.reserve(polygons.size());
  for (const auto& p : polygons) polys.push_back(to_polygon(p));
  PolygonSet set;
  set.join(polys.begin(), polys.end());
  return set;
}

std::vector<PolygonWithHoles> polygons_of(const PolygonSet& set) {
  std::vector<PolygonWithHoles> pwhs;
  set.polygons_with_holes(std::back_inserter(pwhs));
  return pwhs;
}

// Every ring (outer boundaries and holes) of pwhs as points, rounded to double.
template <class F>
void for_each_ring(const std::vector<PolygonWithHoles>& pwhs, RoadSurface& s, F&& f) {
  const auto ring_points = [](const Polygon& ring) {
    std::vector<Vec2> pts;
    for (auto v = ring.vertices_begin(); v != ring.vertices_end(); ++v) pts.push_back(to_vec(*v));
    return pts;
  };
  for (const auto& pwh : pwhs) {
    ++s.polygons;
    f(ring_points(pwh.outer_boundary()));
    for (auto h = pwh.holes_begin(); h != pwh.holes_end(); ++h) {
      ++s.holes;
      f(ring_points(*h));
    }
  }
}

// The inside faces of the constrained Delaunay triangulation of the rings, into s.triangles;
// with_boundary: the ring edges into s.boundary too.
void triangulate(const std::vector<PolygonWithHoles>& pwhs, bool with_boundary, RoadSurface& s) {
  CDT cdt;
  for_each_ring(pwhs, s, [&](const std::vector<Vec2>& ring) {
    for (std::size_t i = 0; i < ring.size(); ++i) {
      const Vec2 a = ring[i], b = ring[(i + 1) % ring.size()];
      if (with_boundary) s.boundary.push_back({a, b});
      if (a.x != b.x || a.y != b.y) cdt.insert_constraint(IK::Point_2(a.x, a.y), IK::Point_2(b.x, b.y));
    }
  });
  if (cdt.dimension() < 2) return;  // nothing inside (a box the union only touches)
  mark_domains(cdt);
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    if (!f->info().inside()) continue;
    const auto& a = f->vertex(0)->point();
    const auto& b = f->vertex(1)->point();
    const auto& c = f->vertex(2)->point();
    s.triangles.push_back({{a.x(), a.y()}, {b.x(), b.y()}, {c.x(), c.y()}});
  }
  s.outline = triangle_outline(s.triangles);
}

// An outline edge along one of the box's sides is the box's own, not a kerb, where the union
// goes on across the side: there the neighbouring box has the same edge the other way round.
// Where the road ends exactly on the side it is a kerb, and only this box has it (the other has
// no triangle there). Tested just outside the box, 1 mm off the edge's midpoint.
void mark_tile_sides(const PolygonSet& all, const Box& box, std::vector<OutlineEdge>& outline) {
  for (auto& e : outline) {
    double nx = 0, ny = 0;
    if (e.a.x == box.min_x && e.b.x == box.min_x) nx = -1;
    if (e.a.x == box.max_x && e.b.x == box.max_x) nx = 1;
    if (e.a.y == box.min_y && e.b.y == box.min_y) ny = -1;
    if (e.a.y == box.max_y && e.b.y == box.max_y) ny = 1;
    if (nx == 0 && ny == 0) continue;
    const EK::Point_2 out(0.5 * (e.a.x + e.b.x) + 1e-3 * nx, 0.5 * (e.a.y + e.b.y) + 1e-3 * ny);
    e.kerb = all.oriented_side(out) != CGAL::ON_POSITIVE_SIDE;
  }
}

}  // namespace

RoadSurface build_road_surface(const RoadGraph& g, const SurfaceOptions& opts) {
  std::vector<std::vector<Vec2>> polygons;
  for (const auto& w : g.ways) {
    std::vector<Vec2> line;
    for (auto n : w.nodes) line.push_back(g.nodes[n]);
    for (auto& p : buffer_polyline(line, 0.5 * w.width_m, opts)) polygons.push_back(std::move(p));
  }
  RoadSurface s;
  s.input_polygons = polygons.size();
  if (polygons.empty()) return s;
  triangulate(polygons_of(union_of(polygons)), true, s);
  return s;
}

RoadSurface build_surface_in(const std::vector<std::vector<Vec2>>& polygons, const Box& box) {
  RoadSurface s;
  s.input_polygons = polygons.size();
  if (polygons.empty()) return s;
  const PolygonSet all = union_of(polygons);
  PolygonSet inside = all;
  inside.intersection(
      to_polygon({{box.min_x, box.min_y}, {box.max_x, box.min_y}, {box.max_x, box.max_y}, {box.min_x, box.max_y}}));
  triangulate(polygons_of(inside), false, s);
  mark_tile_sides(all, box, s.outline);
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
      for (const auto& e : s.outline) out.outline.push_back({sh(e.a), sh(e.b), e.kerb});
      out.polygons += s.polygons;
      out.holes += s.holes;
      out.input_polygons += s.input_polygons;
    }
  return out;
}

}  // namespace dgkit::rasterize
