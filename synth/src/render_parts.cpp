// The moving parts of a frame (render.hpp's Part) as their own Embree scene: every box as 12
// triangles, rebuilt per frame (a few hundred triangles; the world's scene is not touched).
#include <array>

#include "dgkit/rasterize/embree_device.hpp"
#include "world_impl.hpp"

namespace dgkit::synth::detail {

namespace {

// The 8 corners of a box and its 12 triangles (two per face, counter-clockwise from outside).
void add_box(const Part& p, float* v, unsigned* ix, unsigned base) {
  const double c = std::cos(p.yaw), s = std::sin(p.yaw);
  const double hl = p.size.x() / 2, hw = p.size.y() / 2, hh = p.size.z() / 2;
  for (int k = 0; k < 8; ++k) {
    const double lx = (k & 1 ? hl : -hl), ly = (k & 2 ? hw : -hw), lz = (k & 4 ? hh : -hh);
    v[3 * k + 0] = static_cast<float>(p.centre.x() + c * lx - s * ly);
    v[3 * k + 1] = static_cast<float>(p.centre.y() + s * lx + c * ly);
    v[3 * k + 2] = static_cast<float>(p.centre.z() + lz);
  }
  static constexpr std::array<unsigned, 36> kFaces = {0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4,
                                                      2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5};
  for (std::size_t i = 0; i < kFaces.size(); ++i) ix[i] = base + kFaces[i];
}

}  // namespace

PartScene::PartScene(RTCDevice device, const std::vector<Part>& parts) : parts_(parts) {
  if (parts_.empty()) return;
  scene_ = rtcNewScene(device);
  RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                        3 * sizeof(float), 8 * parts_.size()));
  auto* ix = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                            3 * sizeof(unsigned), 12 * parts_.size()));
  for (std::size_t i = 0; i < parts_.size(); ++i)
    add_box(parts_[i], v + 24 * i, ix + 36 * i, static_cast<unsigned>(8 * i));
  rtcCommitGeometry(geom);
  rtcAttachGeometryByID(scene_, geom, 0);
  rtcReleaseGeometry(geom);
  rtcCommitScene(scene_);
  rasterize::check_embree(device, "building the moving parts of a frame");
}

PartScene::~PartScene() {
  if (scene_) rtcReleaseScene(scene_);
}

}  // namespace dgkit::synth::detail
