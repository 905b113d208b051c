#pragma once
// The dgkit dataset format, version 1 (docs/format.md): a folder with dataset.json (the
// manifest), frames.csv (one row per frame) and images/. Reader and writer live here.
#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <map>
#include <mutex>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "dgkit/core/geodesy.hpp"

namespace dgkit {

inline constexpr int kFormatVersion = 1;
inline constexpr const char* kManifestName = "dataset.json";
inline constexpr const char* kFramesName = "frames.csv";
inline constexpr const char* kImagesDir = "images";

// Column names of frames.csv, in order. See docs/format.md for units.
inline constexpr const char* kFrameColumns[] = {
    "sequence", "index", "t_ns", "x",   "y",   "z",   "roll",  "pitch", "yaw",
    "vx",       "vy",    "vz",   "speed", "lat", "lon", "alt", "image", "env"};

struct Frame {
  std::int64_t index = 0;          // 0-based, contiguous within its sequence
  std::int64_t t_ns = 0;           // nanoseconds (source clock; Unix epoch where known)
  Eigen::Vector3d p = Eigen::Vector3d::Zero();  // m, dataset frame (ENU)
  double roll = 0.0, pitch = 0.0, yaw = 0.0;    // rad, see core/pose.hpp
  Eigen::Vector3d v = Eigen::Vector3d::Zero();  // m/s, dataset frame
  double speed = 0.0;                           // m/s, |v|
  GeoPoint geo;                                 // WGS84
  std::string image;  // relative to the dataset (copy mode) or the sequence's image_root
};

struct CameraModel {
  std::string model = "pinhole";  // rectified pinhole, no distortion
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;  // pixels, of the stored images
  int width = 0, height = 0;                      // stored image size
  std::string source;  // e.g. "kitti:image_02 P_rect_02"
};

struct QaFinding {
  std::string sequence;
  std::string kind;        // e.g. "gap", "duplicate_time", "missing_image" (docs/format.md)
  std::int64_t index = -1; // source record (frame/packet) index if applicable
  std::string detail;
};

struct SequenceInfo {
  std::string name;
  std::string env;     // environment / domain label
  std::string source;  // where it was converted from (path as given)
  std::optional<CameraModel> camera;
  std::string image_root;  // only with image mode "reference": absolute folder of the images
  std::int64_t frames = 0;
};

struct FileEntry {
  std::string sha256;  // empty when not checksummed (referenced images)
  std::uintmax_t bytes = 0;
};

struct Manifest {
  int format_version = kFormatVersion;
  std::string source_kind;  // "kitti", ...
  FrameKind frame = FrameKind::kEnuWgs84;
  GeoPoint origin;
  std::string image_mode = "copy";  // "copy" (images/ inside) or "reference"
  int image_width = 0, image_height = 0;  // 0 when images vary (reference mode)
  std::vector<SequenceInfo> sequences;
  std::vector<QaFinding> qa;
  std::map<std::string, FileEntry> files;  // relative path -> digest
  std::string provenance_json = "{}";      // dgkit version, command line, effective options
};

struct Sequence {
  SequenceInfo info;
  std::vector<Frame> frames;
};

struct Dataset {
  std::filesystem::path root;
  Manifest manifest;
  std::vector<Sequence> sequences;

  const Sequence* find(const std::string& name) const;
  // Absolute path of a frame's image.
  std::filesystem::path image_path(const Sequence& seq, const Frame& f) const;
};

struct ReadOptions {
  bool verify_checksums = true;  // hash every listed file (frames.csv is always checked)
  bool check_images = true;      // every frame's image exists
};

// Reads and validates a dataset; throws DataError naming the file and line of the first
// problem (types, units, monotonic time, contiguous indices, contained paths, checksums).
Dataset read_dataset(const std::filesystem::path& root, const ReadOptions& opts = {});

// Writes a dataset folder. Files go to temporary names and are renamed; frames.csv is written
// before the manifest, which is renamed last, so a killed run leaves no valid-looking
// partial dataset. Thread-safe put_file for parallel image writers.
class DatasetWriter {
 public:
  // Creates root if needed and removes temporaries of an earlier killed run.
  explicit DatasetWriter(std::filesystem::path root);

  const std::filesystem::path& root() const { return root_; }
  // Stores bytes at rel (relative, contained) atomically and records their digest.
  void put_file(const std::string& rel, std::span<const std::uint8_t> bytes);
  // Records an existing file (from an interrupted run being resumed); false if absent.
  bool adopt_existing(const std::string& rel);

  // Writes frames.csv, then dataset.json (checksums of all files, frames.csv included).
  void commit(Manifest manifest, const std::vector<Sequence>& sequences);

 private:
  std::filesystem::path root_;
  std::mutex mutex_;
  std::map<std::string, FileEntry> files_;
};

// Serialisation, exposed for tests and tools.
std::string frames_csv(const std::vector<Sequence>& sequences);
std::string manifest_json(const Manifest& m);
Manifest parse_manifest(const std::string& text, const std::string& file_for_errors);

}  // namespace dgkit
