#pragma once
// nuScenes (nutonomy/nuscenes-devkit, docs/schema_nuscenes.md): the JSON tables of one version
// (DATAROOT/VERSION/*.json) and the camera images under DATAROOT; one sequence per scene, the
// front camera's key frames and sweeps with the ego pose of each image. See
// docs/source-nuscenes.md.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "dgkit/convert/source.hpp"

namespace dgkit::convert {

// The latitude/longitude of the origin of a nuScenes location's map ("boston-seaport",
// "singapore-onenorth", "singapore-hollandvillage", "singapore-queenstown"), as the devkit's
// scripts/export_poses.py gives them; nullopt for another name.
std::optional<GeoPoint> nuscenes_map_origin(std::string_view location);

struct NuScenesOptions {
  std::string version = "v1.0-mini";     // the folder of the tables under DATAROOT
  std::vector<std::string> scenes;       // scene names to read; empty: every scene
  std::vector<std::string> locations;    // only the scenes of these log locations; empty: any
  std::string channel = "CAM_FRONT";     // sensor.channel of the camera
  bool key_frames_only = false;          // only the 2 Hz key frames (is_key_frame)
  std::string env;                       // empty: the log's location
  double max_pose_time_offset_s = 0.01;  // ego_pose vs sample_data timestamps: larger is a finding

  // Empty when valid, else "field = value: rule".
  std::string check() const;
};

class NuScenesReader final : public SourceReader {
 public:
  explicit NuScenesReader(NuScenesOptions opts) : opts_(std::move(opts)) {}
  ReaderInfo info() const override;
  // The scenes of dataroot's tables (options.scenes, in that order; else all, in table order).
  // DataError naming the table file and record on a missing table or a malformed record;
  // UsageError for a scene name that is not in the tables or when no scene is left; OptionError
  // ("locations") when the scenes lie on maps more than 50 km apart (Boston and Singapore: one
  // dataset has one ENU frame).
  std::vector<SourceSequence> read_scenes(const std::filesystem::path& dataroot) const;
  // read_scenes when the options select exactly one scene (OptionError otherwise).
  SourceSequence read(const std::filesystem::path& dataroot) const override;

 private:
  NuScenesOptions opts_;
};

}  // namespace dgkit::convert
