#pragma once
// KITTI raw drives as downloaded: <date>/<date>_drive_NNNN_sync/ with oxts/ and image_0X/,
// and <date>/calib_cam_to_cam.txt. See docs/source-kitti.md.
#include <array>
#include <string>
#include <string_view>

#include "dgkit/convert/source.hpp"

namespace dgkit::convert {

// The 30 OXTS fields in file order, as the KITTI devkit defines them (readme of the raw data).
// (The dataformat.txt shipped with the data labels field 14 "ay" again; it is az.)
inline constexpr std::array<const char*, 30> kOxtsFields = {
    "lat", "lon", "alt", "roll",         "pitch",        "yaw",     "vn",      "ve",      "vf",      "vl",
    "vu",  "ax",  "ay",  "az",           "af",           "al",      "au",      "wx",      "wy",      "wz",
    "wf",  "wl",  "wu",  "pos_accuracy", "vel_accuracy", "navstat", "numsats", "posmode", "velmode", "orimode"};

struct OxtsPacket {
  std::array<double, 30> v{};
  double get(std::size_t i) const { return v[i]; }
};

// Parses one OXTS packet line (30 numbers); throws DataError(file, line) naming the field.
OxtsPacket parse_oxts_line(std::string_view line, const std::string& file, std::int64_t line_no);
// Converts a packet to a pose record (attitude and velocity in local ENU).
PoseRecord pose_from_oxts(const OxtsPacket& p, std::int64_t t_ns, std::int64_t record);

// Reads a KITTI timestamps.txt; throws DataError(file, line) on a malformed stamp.
std::vector<std::int64_t> read_kitti_timestamps(const std::filesystem::path& file);

// Camera model of a rectified camera (P_rect_0X, S_rect_0X) from calib_cam_to_cam.txt.
CameraModel read_kitti_camera(const std::filesystem::path& calib, int camera);

// The camera folders of a KITTI raw drive (P_rect_00 .. P_rect_03), the values of --camera.
inline constexpr std::array<std::string_view, 4> kKittiCameras{"image_00", "image_01", "image_02", "image_03"};

struct KittiOptions {
  std::string camera = "image_02";  // one of kKittiCameras
  std::string env = "kitti";

  // Empty when valid, else "field = value: rule" (the camera folder).
  std::string check() const;
};

class KittiReader final : public SourceReader {
 public:
  explicit KittiReader(KittiOptions opts) : opts_(std::move(opts)) {}
  ReaderInfo info() const override;
  SourceSequence read(const std::filesystem::path& drive) const override;

 private:
  KittiOptions opts_;
};

}  // namespace dgkit::convert
