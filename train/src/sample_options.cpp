// TrainOptions -> sample::SourceOptions, and dgtrain's config files (torch-free: built into
// dgkit::train_options with or without LibTorch).
#include "dgkit/train/sample_options.hpp"

#include <nlohmann/json.hpp>

#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"

namespace dgkit::train {

sample::SourceOptions source_options_of(const TrainOptions& o) {
  sample::SourceOptions so;
  so.width = o.image_width;
  so.height = o.image_height;
  so.routemaps = o.routemaps;
  so.future = {o.future_points, o.horizon_s, o.max_gap_s};
  so.camera = o.uses_camera();
  so.route = o.uses_route();
  so.cache_images = o.cache_images;
  so.turn_balance = o.turn_balance;
  so.val_fraction = o.val_fraction;
  so.accel_window_s = o.accel_window_s;
  if (o.kinematics == Kinematics::kHistory) {
    so.history_points = o.history_points;
    so.history_s = o.history_s;
  }
  if (so.live_routemaps()) {
    so.live = sample::live_options(o.map.empty() ? std::string() : o.map[0], o.route, o.crop_width, o.crop_height,
                                   o.crop_resolution, o.jitter_heading_deg, o.jitter_offset_m, o.seed);
    so.live.strict = o.strict_map;
    so.live.cache = o.map_cache;
    if (o.map.size() > 1) so.maps.assign(o.map.begin(), o.map.end());
  }
  return so;
}

namespace {

constexpr SampleKeyword kSampleKeywords[] = {
    {"width", "image_width"},
    {"height", "image_height"},
    {"inputs", "inputs"},
    {"routemaps", "routemaps"},
    {"map", "map"},
    {"route", "route"},
    {"strict_map", "strict_map"},
    {"map_cache", "map_cache"},
    {"crop_width", "crop_width"},
    {"crop_height", "crop_height"},
    {"resolution", "crop_resolution"},
    {"jitter_heading_deg", "jitter_heading_deg"},
    {"jitter_offset_m", "jitter_offset_m"},
    {"seed", "seed"},
    {"poses", "poses"},
    {"val_fraction", "val_fraction"},
    {"future_points", "future_points"},
    {"horizon_s", "horizon_s"},
    {"max_gap_s", "max_gap_s"},
    {"cache", "cache_images"},
    {"accel_window_s", "accel_window_s"},
    {"kinematics", "kinematics"},
    {"history_points", "history_points"},
    {"history_s", "history_s"},
    {"turn_balance", "turn_balance"},
};

}  // namespace

std::span<const SampleKeyword> sample_keywords() { return kSampleKeywords; }

void apply_config_file(TrainOptions& o, const std::filesystem::path& file, const std::string& label) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_file(file));
  } catch (const nlohmann::json::exception& e) {  // parse_error, or out_of_range for 1e999
    throw UsageError(label + ": not valid JSON (" + e.what() + ")");
  }
  apply_json(o, j, label);
}

void apply_config_arg(TrainOptions& o, const std::string& arg) {
  if (arg.empty() || arg.front() != '{') return apply_config_file(o, arg, "--config " + arg);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(arg);
  } catch (const nlohmann::json::exception& e) {
    throw UsageError("--config: not valid JSON (" + std::string(e.what()) + ")");
  }
  apply_json(o, j, "--config");
}

}  // namespace dgkit::train
