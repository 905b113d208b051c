// The outline of a set of disjoint triangles: the edges no other triangle shares (surface.hpp).
#include <algorithm>
#include <tuple>

#include "dgkit/rasterize/surface.hpp"

namespace dgkit::rasterize {

namespace {

bool before(Vec2 p, Vec2 q) { return std::tie(p.x, p.y) < std::tie(q.x, q.y); }

// An edge undirected (lower end first by (x, y)) with +1 for the direction lo → hi, -1 for
// the other.
struct Directed {
  Vec2 lo, hi;
  int sign;
};

bool same_edge(const Directed& e, const Directed& f) {
  return e.lo.x == f.lo.x && e.lo.y == f.lo.y && e.hi.x == f.hi.x && e.hi.y == f.hi.y;
}

}  // namespace

std::vector<OutlineEdge> triangle_outline(const std::vector<Triangle>& triangles) {
  std::vector<Directed> edges;
  edges.reserve(3 * triangles.size());
  for (const Triangle& t : triangles) {
    Vec2 a = t.a, b = t.b, c = t.c;
    if ((b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y) < 0.0) std::swap(b, c);  // counter-clockwise
    for (const auto& [p, q] : {std::pair{a, b}, std::pair{b, c}, std::pair{c, a}}) {
      if (p.x == q.x && p.y == q.y) continue;
      edges.push_back(before(p, q) ? Directed{p, q, 1} : Directed{q, p, -1});
    }
  }
  std::sort(edges.begin(), edges.end(), [](const Directed& e, const Directed& f) {
    return std::tie(e.lo.x, e.lo.y, e.hi.x, e.hi.y) < std::tie(f.lo.x, f.lo.y, f.hi.x, f.hi.y);
  });
  std::vector<OutlineEdge> out;
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i;
    int net = 0;
    for (; j < edges.size() && same_edge(edges[i], edges[j]); ++j) net += edges[j].sign;
    for (; net > 0; --net) out.push_back({edges[i].lo, edges[i].hi});
    for (; net < 0; ++net) out.push_back({edges[i].hi, edges[i].lo});
    i = j;
  }
  return out;
}

std::size_t kerb_edges(const std::vector<OutlineEdge>& outline) {
  return static_cast<std::size_t>(
      std::count_if(outline.begin(), outline.end(), [](const OutlineEdge& e) { return e.kerb; }));
}

}  // namespace dgkit::rasterize
