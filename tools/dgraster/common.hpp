#pragma once
// Options shared by the dgraster subcommands: the map, the crop and the route.
#include <optional>
#include <string>

#include "../common/cli.hpp"
#include "dgkit/rasterize/batch.hpp"
#include "dgkit/rasterize/scene.hpp"

namespace dgkit::tools::dgraster {

struct MapArgs {
  std::string map;
  bool strict = false;
  bool file_frame = false;     // OpenDRIVE: the file's own x/y (crop --x/--y without a frame)
  std::string cache = "none";  // road graph cache file: none, auto (next to the map) or a path
};
struct CropArgs {
  rasterize::CropOptions crop;
  std::string ego;  // "U,V" fractions
};
struct RouteArgs {
  std::string goal;               // "X,Y" in the frame
  rasterize::RouteOptions route;  // route.source set by --route
};

void add_map_options(CLI::App* cmd, MapArgs& a);
void add_crop_options(CLI::App* cmd, CropArgs& a);
void add_route_options(CLI::App* cmd, RouteArgs& a, rasterize::RouteSource default_source);

rasterize::CropOptions resolve(const CropArgs& a);
rasterize::RouteOptions resolve(const RouteArgs& a);
// The dataset's frames without checksum or image checks (crops need the poses only;
// frames.csv is still verified).
Dataset read_dataset_poses(const std::string& dir);

// Reads the map into frame (only the ways that reach region, when given: MapOptions::region),
// prints warnings for what a cut extract lacks.
rasterize::RoadGraph load_map(const MapArgs& a, const LocalFrame& frame,
                              std::optional<rasterize::MapRegion> region = std::nullopt);
std::unique_ptr<rasterize::Scene> build_scene(const rasterize::RoadGraph& g);

nlohmann::json crop_json(const rasterize::CropOptions& c);
nlohmann::json route_json(const rasterize::RouteOptions& r);

}  // namespace dgkit::tools::dgraster
