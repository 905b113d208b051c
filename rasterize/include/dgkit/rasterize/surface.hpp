#pragma once
// Road surface geometry (CGAL, behind this header): every drivable way buffered by half its
// width (a rectangle per segment, a disc at ends and bends), all unioned exactly
// (Polygon_set_2, exact kernel), then triangulated (constrained Delaunay, inside faces only).
// The union makes the triangles disjoint, so the rasteriser can add their coverage without
// double counting, and the triangles' outline is both how crops fill the road and, where it is
// the union's boundary, the road edge (kerb) layer. build_surface_in does the
// same for the part of the union inside one box: the lazily built tiles of scene.hpp.
#include <cstddef>
#include <functional>
#include <vector>

#include "dgkit/map/graph.hpp"

namespace dgkit::rasterize {

// The road map's types, as the drawing uses them (dgkit/map).
using map::Edge;
using map::RoadGraph;
using map::Vec2;
using map::Way;

struct Triangle {
  Vec2 a, b, c;
};
struct Segment {
  Vec2 a, b;
};
// An edge of a surface's outline, directed with the surface on its left; kerb: a road edge
// (the edge layer draws it), false for the edges a tile adds along its sides where the road
// goes on into the next tile.
struct OutlineEdge {
  Vec2 a, b;
  bool kerb = true;
};

struct SurfaceOptions {
  int disc_sides = 12;    // polygon sides of the disc at way ends and bends
  double bend_rad = 0.0;  // a disc at an interior node only where the way turns more (rad;
                          // 0: at every node, so slight bends leave no notch in the edge)
};

struct RoadSurface {
  std::vector<Triangle> triangles;   // disjoint, covering the union
  std::vector<Segment> boundary;     // rings of the whole union (build_road_surface: dgsynth's kerb walls)
  std::vector<OutlineEdge> outline;  // triangle_outline(triangles): how crops draw the surface
  std::size_t polygons = 0, holes = 0, input_polygons = 0;
};

// Buffered polygons of one polyline (exposed for routes and tests): rectangles and discs,
// counter-clockwise, possibly overlapping.
std::vector<std::vector<Vec2>> buffer_polyline(const std::vector<Vec2>& line, double half_width,
                                               const SurfaceOptions& opts = {});
// The same polygons in the same order, each handed to f(points, count) as it is made (no
// allocation per polygon: crops draw routes so).
void for_each_buffer_polygon(const std::vector<Vec2>& line, double half_width, const SurfaceOptions& opts,
                             const std::function<void(const Vec2*, int)>& f);

// The triangles' edges that no other triangle shares, directed so that their triangle lies on
// the left (counter-clockwise), in a deterministic order: the surface as signed crossings.
// Every shared edge (the same two end points, bit for bit) appears once in each direction, so
// along any line the crossings of the outline add up to exactly what the triangles cover.
// A tile's outline includes its edges on the tile's sides: the neighbouring tile's outline
// has them in the other direction, and a crop drawing both tiles cancels them. Every edge
// returned is a kerb; build_surface_in marks the tile's own.
std::vector<OutlineEdge> triangle_outline(const std::vector<Triangle>& triangles);
// The kerb edges of an outline (those the edge layer draws): SceneStats::edges.
std::size_t kerb_edges(const std::vector<OutlineEdge>& outline);

RoadSurface build_road_surface(const RoadGraph& g, const SurfaceOptions& opts = {});

// An axis-aligned box [min_x, max_x) x [min_y, max_y) (m).
struct Box {
  double min_x = 0, min_y = 0, max_x = 0, max_y = 0;
};

// The surface of the union of polygons (as buffer_polyline gives them) inside box: triangles
// of the union clipped exactly to the box (so the triangles of neighbouring boxes are disjoint
// and meet on shared vertices) and their outline, its edges along the box's sides not kerbs
// where the union goes on across (no boundary: crops draw kerbs from the outline). Equal to
// build_road_surface's surface inside box when polygons holds every polygon that reaches it.
RoadSurface build_surface_in(const std::vector<std::vector<Vec2>>& polygons, const Box& box);

// The same surface shifted by (dx, dy) appended n times (bench: a map n times larger).
RoadSurface tile_surface(const RoadSurface& s, int nx, int ny, double dx, double dy);

}  // namespace dgkit::rasterize
