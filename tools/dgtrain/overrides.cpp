#include "overrides.hpp"

#include <filesystem>

namespace dgkit::tools::dgtrain {

void add_data_overrides(CLI::App* c, Overrides& given) {
  using O = train::TrainOptions;
  name_flag("routemaps", "--routemaps");  // sample::DataSource's OptionError
  add_override(c, given, "--routemaps", &O::routemaps,
               "route-map set (default: the only one), or live: crops drawn at load time from --map");
  c->add_option_function<std::vector<std::string>>(
       "--map",
       [&given](const std::vector<std::string>& maps) {
         std::vector<std::string> abs;  // stored absolute: predict runs elsewhere
         for (const auto& m : maps) abs.push_back(std::filesystem::absolute(m).string());
         given.push_back([abs](train::TrainOptions& o) { o.map = abs; });
       },
       "--routemaps live: OSM (.osm, .osm.bz2, .pbf) or OpenDRIVE (.xodr) map the crops are drawn from; one for all "
       "datasets or one per --dataset, in order")
      ->allow_extra_args(false);
  c->add_flag_callback(
      "--strict-map", [&given] { given.push_back([](train::TrainOptions& o) { o.strict_map = true; }); },
      "--routemaps live: a drivable way referencing a node not in the map file is an error");
  name_flag("map_cache", "--map-cache");  // map::load_map's OptionError
  add_override(c, given, "--map-cache", &O::map_cache,
               "--routemaps live: parsed road graph cache (OSM maps): none, auto (MAP.dgkit-graph next to each map) "
               "or a file (one map)");
  add_override(c, given, "--route", &O::route, "--routemaps live: route layer (default graph)");
  add_override(c, given, "--jitter-heading", &O::jitter_heading_deg,
               "--routemaps live: turn each training crop by U(-D, D) degrees");
  add_override(c, given, "--jitter-offset", &O::jitter_offset_m,
               "--routemaps live: move each training crop by U(-M, M) m along and across");
  add_override(c, given, "--poses", &O::poses,
               "pose set of the dataset (e.g. icp from dgalign map; default: frames.csv)");
  add_override(c, given, "--inputs", &O::inputs, "what the encoder sees (docs/dgtrain.md#input-ablations)");
  add_override(c, given, "--kinematics", &O::kinematics, "what the encoder's head gets beside the image");
}

void apply(const Overrides& given, train::TrainOptions& o) {
  for (const auto& set : given) set(o);
}

}  // namespace dgkit::tools::dgtrain
