#pragma once
// Bench2Drive (Thinklab-SJTU/Bench2Drive, docs/anno.md): CARLA leaderboard-2 clips, one folder
// each, with anno/NNNNN.json.gz per frame and camera/rgb_front/NNNNN.jpg, 10 Hz. See
// docs/source-bench2drive.md.
#include <optional>
#include <string>

#include "dgkit/convert/source.hpp"
#include "dgkit/core/enum_table.hpp"

namespace dgkit::convert {

// What names a clip's environment when --env is not given.
enum class B2dEnvBy { kWeather, kTown, kScenario };
inline constexpr auto kB2dEnvByNames = make_enum_table<B2dEnvBy>(
    {{B2dEnvBy::kWeather, "weather"}, {B2dEnvBy::kTown, "town"}, {B2dEnvBy::kScenario, "scenario"}});

// Where the ego pose comes from: the annotation's x, y and compass theta (as Bench2Drive's own
// converters read it), or the ego box's world2ego (the actor transform, full attitude).
enum class B2dPose { kAnno, kBox };
inline constexpr auto kB2dPoseNames = make_enum_table<B2dPose>({{B2dPose::kAnno, "anno"}, {B2dPose::kBox, "box"}});

// The parts of a clip folder's name: "Scenario_TownNN_RouteN_WeatherN" (the released clips) or
// "TownNN_weatherN_routeN" inside a "Scenario/" folder (docs/anno.md's tree).
struct B2dClipName {
  std::string scenario;  // e.g. "AccidentTwoWays"
  std::string town;      // e.g. "Town12"
  std::string route;     // e.g. "Route1444"
  std::string weather;   // e.g. "Weather9"
};
std::optional<B2dClipName> parse_bench2drive_clip(const std::filesystem::path& clip);

struct Bench2DriveOptions {
  std::string env;  // empty: the clip name's part chosen by env_by
  B2dEnvBy env_by = B2dEnvBy::kWeather;
  B2dPose pose = B2dPose::kAnno;
  double fps = 10.0;                   // frames per second of the NNNNN numbering
  std::filesystem::path xodr_dir;      // TownNN.xodr per clip (its <geoReference>); empty: georef
  GeoPoint georef;                     // map georeference when xodr_dir is empty (CARLA: 0,0,0)
  double heading_tolerance_deg = 2.0;  // theta vs world2ego yaw: a larger difference is a finding
  double position_tolerance_m = 3.0;   // x, y vs world2ego translation: likewise

  // Empty when valid, else "field = value: rule".
  std::string check() const;
};

class Bench2DriveReader final : public SourceReader {
 public:
  explicit Bench2DriveReader(Bench2DriveOptions opts) : opts_(std::move(opts)) {}
  ReaderInfo info() const override;
  // One clip folder (holding anno/ and camera/rgb_front/).
  SourceSequence read(const std::filesystem::path& clip) const override;

 private:
  Bench2DriveOptions opts_;
};

}  // namespace dgkit::convert
