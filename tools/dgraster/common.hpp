#pragma once
// Options shared by the dgraster subcommands: the crop and the route (the map: ../common/map_cli.hpp).
#include <optional>
#include <string>

#include "../common/cli.hpp"
#include "../common/map_cli.hpp"
#include "dgkit/rasterize/batch.hpp"
#include "dgkit/rasterize/scene.hpp"

namespace dgkit::tools::dgraster {

struct CropArgs {
  rasterize::CropOptions crop;
  std::string ego;  // "U,V" fractions
};
struct RouteArgs {
  std::string goal;         // "X,Y" in the frame
  map::RouteOptions route;  // route.source set by --route
};

void add_crop_options(CLI::App* cmd, CropArgs& a);
void add_route_options(CLI::App* cmd, RouteArgs& a, map::RouteSource default_source);

rasterize::CropOptions resolve(const CropArgs& a);
map::RouteOptions resolve(const RouteArgs& a);
// The dataset's frames without checksum or image checks (crops need the poses only;
// frames.csv is still verified).
Dataset read_dataset_poses(const std::string& dir);

std::unique_ptr<rasterize::Scene> build_scene(const map::RoadGraph& g);

nlohmann::json crop_json(const rasterize::CropOptions& c);
nlohmann::json route_json(const map::RouteOptions& r);

}  // namespace dgkit::tools::dgraster
