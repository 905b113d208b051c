// Polygon-with-holes triangulation (CGAL constrained Delaunay; faces marked inside by their
// nesting depth from the infinite face, as in CGAL's polygon_triangulation example).
#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>

#include <list>

#include "world_impl.hpp"

namespace dgkit::synth::detail {

namespace {

struct FaceInfo {
  int nesting = -1;
  bool inside() const { return nesting % 2 == 1; }
};
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_2<K>;
using Fbi = CGAL::Triangulation_face_base_with_info_2<FaceInfo, K>;
using Fb = CGAL::Constrained_triangulation_face_base_2<K, Fbi>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using CDT = CGAL::Constrained_Delaunay_triangulation_2<K, Tds, CGAL::Exact_predicates_tag>;

void mark(CDT& cdt, CDT::Face_handle start, int level, std::list<CDT::Edge>& border) {
  if (start->info().nesting != -1) return;
  std::list<CDT::Face_handle> queue{start};
  while (!queue.empty()) {
    CDT::Face_handle f = queue.front();
    queue.pop_front();
    if (f->info().nesting != -1) continue;
    f->info().nesting = level;
    for (int i = 0; i < 3; ++i) {
      CDT::Edge e(f, i);
      CDT::Face_handle n = f->neighbor(i);
      if (n->info().nesting == -1) {
        if (cdt.is_constrained(e))
          border.push_back(e);
        else
          queue.push_back(n);
      }
    }
  }
}

void insert_ring(CDT& cdt, const std::vector<map::Vec2>& ring) {
  if (ring.size() < 3) return;
  std::vector<CDT::Vertex_handle> vs;
  vs.reserve(ring.size());
  for (const auto& p : ring) vs.push_back(cdt.insert(K::Point_2(p.x, p.y)));
  for (std::size_t i = 0; i < vs.size(); ++i) {
    const auto& a = vs[i];
    const auto& b = vs[(i + 1) % vs.size()];
    if (a != b) cdt.insert_constraint(a, b);
  }
}

}  // namespace

std::vector<std::array<map::Vec2, 3>> triangulate(const std::vector<map::Vec2>& outer,
                                                  const std::vector<std::vector<map::Vec2>>& holes) {
  CDT cdt;
  insert_ring(cdt, outer);
  for (const auto& h : holes) insert_ring(cdt, h);
  std::vector<std::array<map::Vec2, 3>> out;
  if (cdt.dimension() != 2) return out;
  std::list<CDT::Edge> border;
  mark(cdt, cdt.infinite_face(), 0, border);
  while (!border.empty()) {
    CDT::Edge e = border.front();
    border.pop_front();
    CDT::Face_handle n = e.first->neighbor(e.second);
    if (n->info().nesting == -1) mark(cdt, n, e.first->info().nesting + 1, border);
  }
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    if (!f->info().inside()) continue;
    std::array<map::Vec2, 3> t;
    for (int i = 0; i < 3; ++i) t[i] = {f->vertex(i)->point().x(), f->vertex(i)->point().y()};
    out.push_back(t);
  }
  return out;
}

}  // namespace dgkit::synth::detail
