// The whole scene: Embree 3 BVH and point queries (the only translation unit that includes
// Embree); the lazily tiled one is src/scene_tiles.cpp.
#include <embree3/rtcore.h>
#include <pmmintrin.h>
#include <xmmintrin.h>

#include <algorithm>
#include <stdexcept>
#include <string>

#include "dgkit/rasterize/embree_device.hpp"
#include "dgkit/rasterize/scene.hpp"
#include "scene_tiles.hpp"

namespace dgkit::rasterize {

namespace {

constexpr unsigned kTriangleGeom = 0;
constexpr unsigned kOutlineGeom = 1;

void edge_bounds(const RTCBoundsFunctionArguments* args) {
  const auto* segs = static_cast<const OutlineEdge*>(args->geometryUserPtr);
  const OutlineEdge& s = segs[args->primID];
  RTCBounds* b = args->bounds_o;
  b->lower_x = static_cast<float>(std::min(s.a.x, s.b.x));
  b->lower_y = static_cast<float>(std::min(s.a.y, s.b.y));
  b->upper_x = static_cast<float>(std::max(s.a.x, s.b.x));
  b->upper_y = static_cast<float>(std::max(s.a.y, s.b.y));
  b->lower_z = -0.01f;
  b->upper_z = 0.01f;
}

struct Collect {
  const RoadSurface* surface;
  Candidates* out;
};

bool collect(RTCPointQueryFunctionArguments* args) {
  const auto* c = static_cast<const Collect*>(args->userPtr);
  if (args->geomID == kTriangleGeom)
    c->out->triangles.push_back(&c->surface->triangles[args->primID]);
  else
    c->out->outline.push_back(&c->surface->outline[args->primID]);
  return false;  // the query domain is unchanged
}

// Segments as an Embree user geometry (bounds only: point queries, no rays).
void attach_segments(RTCDevice device, RTCScene scene, std::vector<OutlineEdge>& segs, unsigned id) {
  if (segs.empty()) return;
  RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_USER);
  rtcSetGeometryUserPrimitiveCount(g, static_cast<unsigned>(segs.size()));
  rtcSetGeometryUserData(g, segs.data());
  rtcSetGeometryBoundsFunction(g, edge_bounds, segs.data());
  rtcCommitGeometry(g);
  rtcAttachGeometryByID(scene, g, id);
  rtcReleaseGeometry(g);
}

}  // namespace

struct Scene::Impl {
  RoadSurface surface;
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;      // the outline's edges
  RTCScene triangles = nullptr;  // triangles, queried with their own disc
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (triangles) rtcReleaseScene(triangles);
    if (device) rtcReleaseDevice(device);
  }
};

void set_denormal_flags_for_this_thread() {
  _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
  _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
}

Scene::Scene(RoadSurface surface) : impl_(std::make_unique<Impl>()) {
  impl_->surface = std::move(surface);
  RoadSurface& surf = impl_->surface;
  if (surf.outline.empty()) surf.outline = triangle_outline(surf.triangles);  // a surface made by hand
  set_denormal_flags_for_this_thread();
  impl_->device = new_embree_device();
  impl_->scene = rtcNewScene(impl_->device);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_MEDIUM);
  impl_->triangles = rtcNewScene(impl_->device);
  rtcSetSceneBuildQuality(impl_->triangles, RTC_BUILD_QUALITY_MEDIUM);

  const auto& tris = surf.triangles;
  if (!tris.empty()) {
    RTCGeometry tg = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(
        rtcSetNewGeometryBuffer(tg, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 3 * tris.size()));
    auto* ix = static_cast<unsigned*>(
        rtcSetNewGeometryBuffer(tg, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), tris.size()));
    for (std::size_t i = 0; i < tris.size(); ++i) {
      const Vec2 p[3] = {tris[i].a, tris[i].b, tris[i].c};
      for (int k = 0; k < 3; ++k) {
        v[9 * i + 3 * k + 0] = static_cast<float>(p[k].x);
        v[9 * i + 3 * k + 1] = static_cast<float>(p[k].y);
        v[9 * i + 3 * k + 2] = 0.0f;
        ix[3 * i + k] = static_cast<unsigned>(3 * i + k);
      }
    }
    rtcCommitGeometry(tg);
    rtcAttachGeometryByID(impl_->triangles, tg, kTriangleGeom);
    rtcReleaseGeometry(tg);
  }

  attach_segments(impl_->device, impl_->scene, surf.outline, kOutlineGeom);

  rtcCommitScene(impl_->scene);
  rtcCommitScene(impl_->triangles);
  check_embree(impl_->device, "building the scene");
}

Scene::Scene(const RoadGraph& g, const SceneOptions& opts) : tiles_(std::make_unique<Tiles>(g, opts)) {}

Scene::~Scene() = default;

SceneStats Scene::stats() const {
  if (tiles_) return tiles_->stats();
  return {1, 1, impl_->surface.triangles.size(), kerb_edges(impl_->surface.outline)};
}

void Scene::query(Vec2 center, double radius, Candidates& out) const { query(center, radius, center, radius, out); }

void Scene::query(Vec2 center, double radius, Vec2 triangles_center, double triangles_radius, Candidates& out) const {
  out.triangles.clear();
  out.outline.clear();
  if (tiles_) {
    tiles_->query(center, radius, triangles_center, triangles_radius, out);
    return;
  }
  // Each primitive once: a medium-quality BVH never splits a primitive between nodes (only
  // RTC_BUILD_QUALITY_HIGH makes spatial splits, and never for user geometry), so nothing is
  // reported twice (test RasterTilesOxford.QueriesReportEachPrimitiveOnce). The order is the
  // traversal's; coverage adds integers, so no output byte depends on it.
  const auto run = [&](RTCScene scene, Vec2 c, double r) {
    alignas(16) RTCPointQuery q;
    q.x = static_cast<float>(c.x);
    q.y = static_cast<float>(c.y);
    q.z = 0.0f;
    q.time = 0.0f;
    q.radius = static_cast<float>(r);
    RTCPointQueryContext ctx;
    rtcInitPointQueryContext(&ctx);
    Collect collected{&impl_->surface, &out};
    rtcPointQuery(scene, &q, &ctx, collect, &collected);
  };
  if (!impl_->surface.outline.empty()) run(impl_->scene, center, radius);
  if (!impl_->surface.triangles.empty()) run(impl_->triangles, triangles_center, triangles_radius);
}

}  // namespace dgkit::rasterize
