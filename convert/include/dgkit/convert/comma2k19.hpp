#pragma once
// comma2k19 (commaai/comma2k19): one-minute segments `Chunk_N/<dongle_id>|<route time>/<segment>/`
// with video.hevc (20 Hz) and global_pose/ (NumPy arrays without extension) of the road-facing
// camera. See docs/source-comma2k19.md.
#include <filesystem>
#include <optional>
#include <string>

#include "dgkit/convert/source.hpp"
#include "dgkit/core/enum_table.hpp"

namespace dgkit::convert {

// The dongle ids of comma2k19's two cars (its README) and their environment labels.
inline constexpr const char* kComma2k19Rav4Dongle = "b0c9d2329ad1606b";   // chunks 1-2
inline constexpr const char* kComma2k19CivicDongle = "99c94dc769b5d96e";  // chunks 3-10

// Which environment a segment gets: its car ("rav4", "civic"; another dongle id as itself) or its
// chunk ("chunk1" ... "chunk10").
enum class Comma2k19EnvBy { kCar, kChunk };
inline constexpr auto kComma2k19EnvByNames =
    make_enum_table<Comma2k19EnvBy>({{Comma2k19EnvBy::kCar, "car"}, {Comma2k19EnvBy::kChunk, "chunk"}});

// How the vehicle's attitude follows from the camera's (device frame: x forward, y right, z down).
enum class Comma2k19Mount {
  kVelocity,  // the camera rotated by the segment's mount yaw and pitch: the mean direction of
              // travel in the device frame (frames faster than 2 m/s), so body x is the heading
  kNone,      // body = device frame (x forward, y left, z up after the axis flip), no correction
};
inline constexpr auto kComma2k19MountNames =
    make_enum_table<Comma2k19Mount>({{Comma2k19Mount::kVelocity, "velocity"}, {Comma2k19Mount::kNone, "none"}});

// The parts of a segment's path: ".../Chunk_3/99c94dc769b5d96e|2018-05-01--08-13-53/12".
struct Comma2k19SegmentId {
  std::string dongle;        // "99c94dc769b5d96e"
  std::string route_time;    // "2018-05-01--08-13-53"
  std::string segment;       // "12"
  std::optional<int> chunk;  // 3, when a parent folder is Chunk_N / Dataset_chunk_N
  std::string sequence_name() const { return dongle + "_" + route_time + "_" + segment; }
};
// Throws DataError naming the folder when its parent is not "<16 hex digits>|<time>" (or the
// "_" spelling of utils/unzip_msft_fs.py) or its name not a segment number.
Comma2k19SegmentId parse_comma2k19_segment(const std::filesystem::path& dir);

// The label of a segment under env_by; "" when env_by is kChunk and no chunk is known.
std::string comma2k19_env(const Comma2k19SegmentId& id, Comma2k19EnvBy env_by);

// camera_intrinsics.txt: a 3x3 matrix as NumPy prints it ("[[910, 0, 582], [0, 910, 437], [0, 0,
// 1]]"). Returns fx, fy, cx, cy (width and height 0); DataError naming the file unless it is nine
// finite numbers with fx, fy > 0, no skew and a last row 0 0 1.
CameraIntrinsics read_comma2k19_intrinsics(const std::filesystem::path& file);
// The matrix of the repository's camera_intrinsics.txt (1164x874 frames), used when none is found.
CameraIntrinsics comma2k19_published_intrinsics();

struct Comma2k19Options {
  std::string env;  // non-empty: this label for every segment (--env LABEL)
  Comma2k19EnvBy env_by = Comma2k19EnvBy::kCar;
  Comma2k19Mount mount = Comma2k19Mount::kVelocity;
  std::filesystem::path intrinsics;  // empty: camera_intrinsics.txt in the segment or up to 4
                                     // folders above it, else comma2k19_published_intrinsics()
};

class Comma2k19Reader final : public SourceReader {
 public:
  explicit Comma2k19Reader(Comma2k19Options opts) : opts_(std::move(opts)) {}
  ReaderInfo info() const override;
  // One segment folder (holding video.hevc and global_pose/).
  SourceSequence read(const std::filesystem::path& segment) const override;

  // The intrinsics file read for a segment (opts.intrinsics, or the one found), empty when the
  // published matrix is used.
  std::filesystem::path intrinsics_file(const std::filesystem::path& segment) const;

 private:
  Comma2k19Options opts_;
};

}  // namespace dgkit::convert
