#pragma once
// Pinhole intrinsics and the one rule for how they follow an image through a resize or a crop.
// The dataset's camera model (dataset.hpp CameraModel) and the renderer's camera (synth) are
// these intrinsics. Pixel centres sit at integer coordinates: the image spans -0.5 .. size - 0.5.

namespace dgkit {

struct CameraIntrinsics {
  int width = 0, height = 0;                      // image size, pixels
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;  // focal lengths and principal point, pixels

  // The same camera with its image resampled by sx horizontally and sy vertically (to
  // round(width * sx) x round(height * sy) pixels): f' = f s, and c' = (c + 0.5) s - 0.5, so that
  // the image edge (-0.5) stays the image edge.
  CameraIntrinsics scaled(double sx, double sy) const;
  // The image resampled to exactly w x h pixels: scaled(w / width, h / height) with that size.
  CameraIntrinsics resized(int w, int h) const;
  // The w x h window of the image whose top-left pixel is (x, y): c' = c - (x, y).
  CameraIntrinsics cropped(int x, int y, int w, int h) const;
};

}  // namespace dgkit
