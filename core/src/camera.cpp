#include "dgkit/core/camera.hpp"

#include <cmath>

namespace dgkit {

namespace {

// f' = f s, c' = (c + 0.5) s - 0.5 (pixel centres at integer coordinates); size left to the caller.
CameraIntrinsics rescale(const CameraIntrinsics& c, double sx, double sy) {
  CameraIntrinsics s = c;
  s.fx = c.fx * sx;
  s.fy = c.fy * sy;
  s.cx = (c.cx + 0.5) * sx - 0.5;
  s.cy = (c.cy + 0.5) * sy - 0.5;
  return s;
}

}  // namespace

CameraIntrinsics CameraIntrinsics::scaled(double sx, double sy) const {
  CameraIntrinsics s = rescale(*this, sx, sy);
  s.width = static_cast<int>(std::lround(width * sx));
  s.height = static_cast<int>(std::lround(height * sy));
  return s;
}

CameraIntrinsics CameraIntrinsics::resized(int w, int h) const {
  CameraIntrinsics s = rescale(*this, static_cast<double>(w) / width, static_cast<double>(h) / height);
  s.width = w;
  s.height = h;
  return s;
}

CameraIntrinsics CameraIntrinsics::cropped(int x, int y, int w, int h) const {
  CameraIntrinsics s = *this;
  s.cx -= x;
  s.cy -= y;
  s.width = w;
  s.height = h;
  return s;
}

}  // namespace dgkit
