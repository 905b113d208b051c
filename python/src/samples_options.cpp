// dgkit.Samples' options: dgtrain's preset and config (dgkit::train_options), then the keyword
// arguments given, as dgtrain's flags go over them.
#include "samples_options.hpp"

#include <nlohmann/json.hpp>

#include "dgkit/core/error.hpp"
#include "dgkit/train/sample_options.hpp"

namespace dgkit::python {

namespace {

// dgtrain's --preset; none given is its default, cpu-small.
train::TrainOptions preset_of(const Opt<std::string>& name) {
  return train::preset(name.value_or("cpu-small"), "preset");
}

// The config over the preset, read as dgtrain reads --config (a dict as if it were the file's
// object): UsageError naming the key or the file, DataError when the file cannot be read.
void apply_config(const Config& c, train::TrainOptions& o) {
  if (const auto* file = std::get_if<std::filesystem::path>(&c)) {
    train::apply_config_file(o, *file, "config " + file->string());
    return;
  }
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(py::module_::import("json").attr("dumps")(std::get<py::dict>(c)).cast<std::string>());
  } catch (const py::error_already_set& e) {  // json.dumps: a value JSON cannot hold
    throw UsageError(std::string("config: not a JSON object of options (") + e.what() + ")");
  } catch (const nlohmann::json::exception& e) {  // NaN or infinity, which json.dumps writes
    throw UsageError(std::string("config: not valid JSON (") + e.what() + ")");
  }
  train::apply_json(o, j, "config");
}

// inputs (dgtrain's, docs/dgtrain.md#input-ablations) and camera=False, which drops the camera.
void set_inputs(const Given& g, train::TrainOptions& o) {
  if (g.inputs) {
    throw_if_invalid(train::input_set_rule(*g.inputs));  // the values dgtrain's --inputs takes
    o.inputs = *g.inputs;
  }
  if (g.camera.value_or(true)) return;
  if (g.inputs && g.inputs->find("camera") != std::string::npos)
    throw UsageError("camera=False contradicts inputs='" + *g.inputs + "' (give one of them)");
  o.inputs = o.uses_route() ? "route" : "none";
}

// The keyword arguments given, over the preset and config as dgtrain's flags go over them.
void apply_given(const Given& g, train::TrainOptions& o) {
  const auto set = [](auto& field, const auto& value) {
    if (value) field = *value;
  };
  set(o.image_width, g.width);
  set(o.image_height, g.height);
  set(o.routemaps, g.routemaps);
  if (g.map) {
    o.map.clear();
    for (const auto& m : as_list(*g.map)) o.map.push_back(m.string());
  }
  set(o.route, g.route);
  set(o.crop_width, g.crop_width);
  set(o.crop_height, g.crop_height);
  set(o.crop_resolution, g.resolution);
  set(o.jitter_heading_deg, g.jitter_heading_deg);
  set(o.jitter_offset_m, g.jitter_offset_m);
  set(o.seed, g.seed);
  set(o.poses, g.poses);
  set(o.val_fraction, g.val_fraction);
  set(o.future_points, g.future_points);
  set(o.horizon_s, g.horizon_s);
  set(o.max_gap_s, g.max_gap_s);
  set(o.cache_images, g.cache);
  set(o.history_s, g.history_s);
  set(o.turn_balance, g.turn_balance);
  set(o.strict_map, g.strict_map);
  if (g.map_cache) o.map_cache = g.map_cache->string();
  set_inputs(g, o);
}

}  // namespace

train::TrainOptions train_options(const SampleArgs& a) {
  train::TrainOptions o = preset_of(a.preset);
  if (a.config) apply_config(*a.config, o);
  apply_given(a.given, o);
  // Without a preset or config Samples keeps its own rules (any image size, for one).
  if (a.preset || a.config) throw_if_invalid(o.check());
  return o;
}

sample::SourceOptions source_options(const SampleArgs& a, const train::TrainOptions& o) {
  sample::SourceOptions so = train::source_options_of(o);
  if (so.width < 1 || so.height < 1 || so.width > 4096 || so.height > 4096)
    throw UsageError("width, height = " + std::to_string(so.width) + ", " + std::to_string(so.height) +
                     ": must be in [1, 4096]");
  so.future = future_options(o.future_points, o.horizon_s, o.max_gap_s);
  so.full_future_only = a.full_future_only;
  if (a.given.history_points) {
    so.history_points = *a.given.history_points;
    so.history_s = o.history_s;
  }
  if (so.live_routemaps()) {
    for (const auto& m : o.map) require_exists(m, "map");
  } else if (!o.map.empty() && so.route) {
    throw UsageError("map: only with routemaps='live' (crop files come from DATASET/routemaps/<set>/)");
  }
  return so;
}

}  // namespace dgkit::python
