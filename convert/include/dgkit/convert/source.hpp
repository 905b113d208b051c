#pragma once
// One interface for every raw source: a reader turns one input (a drive, a run, a log) into
// pose and image records of the common schema; projection, interpolation, QA, image
// processing and writing are shared (convert/pipeline.hpp).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "dgkit/core/dataset.hpp"
#include "dgkit/core/geodesy.hpp"

namespace dgkit::convert {

// A pose measurement: geodetic position and attitude/velocity in the local ENU axes at that
// position (the pipeline rotates them into the dataset frame).
struct PoseRecord {
  std::int64_t t_ns = 0;
  GeoPoint geo;
  Eigen::Quaterniond q_local = Eigen::Quaterniond::Identity();  // body -> local ENU
  Eigen::Vector3d v_local = Eigen::Vector3d::Zero();            // m/s, local ENU
  std::int64_t record = 0;                                      // source record number, for messages
};

struct ImageRecord {
  std::int64_t t_ns = 0;
  std::filesystem::path file;  // absolute or relative to the working folder
  std::int64_t record = 0;
  // >= 0: file is a video and this is the frame's number in it (display order, from 0); the
  // image stage decodes each video once, in order (copy mode only). -1: file is an image.
  std::int64_t video_frame = -1;
};

// How the pipeline turns a source image file into a colour image before resizing (copy mode).
// Steps in order: read (unchanged depth/channels when bayer is set), demosaic, undistortion
// LUT, crop. The camera model is adjusted for the crop before the resize scaling.
struct ImageDecode {
  std::string bayer;  // "" (already colour), or the sensor's 2x2 pattern from the top-left
                      // pixel: "GBRG", "RGGB", "BGGR", "GRBG"
  int crop_x = 0, crop_y = 0, crop_w = 0, crop_h = 0;  // pixels of the native image; w = 0: none
  std::filesystem::path lut;                           // undistortion LUT: float64 u plane then v plane, native size
                                                       // (RobotCar SDK layout); empty: none
};

struct SourceSequence {
  std::string name;                  // sequence name in the dataset
  std::string env;                   // environment label
  std::string source;                // input path as given
  std::filesystem::path image_root;  // folder the image files live in (reference mode)
  std::vector<PoseRecord> poses;
  std::vector<ImageRecord> images;
  std::optional<CameraModel> camera;  // of the source images (native size)
  std::vector<QaFinding> qa;          // reader-specific findings
  ImageDecode decode;                 // how to decode the image files (default: colour files)
  // Dataset origin to use when --origin is not given (e.g. the map georeference of a
  // simulator); the first sequence that has one wins, before any first pose.
  std::optional<GeoPoint> origin_hint;
};

struct ReaderInfo {
  std::string_view name;         // subcommand name, e.g. "kitti"
  std::string_view description;  // one line, used for --help
  std::string_view doc;          // documentation page, e.g. "docs/source-kitti.md"
};

class SourceReader {
 public:
  virtual ~SourceReader() = default;
  virtual ReaderInfo info() const = 0;
  // Reads one input; throws DataError (file, line) on malformed data, records recoverable
  // problems (missing files, count mismatches) as QA findings.
  virtual SourceSequence read(const std::filesystem::path& input) const = 0;
};

}  // namespace dgkit::convert
