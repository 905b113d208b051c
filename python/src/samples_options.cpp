// dgkit.Samples' options: dgtrain's preset and config (dgkit::train_options), then the keyword
// arguments given, as dgtrain's flags go over them.
#include "samples_options.hpp"

#include <cmath>
#include <cstdlib>
#include <nlohmann/json.hpp>

#include "dgkit/core/error.hpp"
#include "dgkit/train/sample_options.hpp"

namespace dgkit::python {

namespace {

// dgtrain's --preset; none given is its default, cpu-small.
train::TrainOptions preset_of(const Opt<std::string>& name) {
  return train::preset(name.value_or(train::kDefaultPreset), "preset");
}

// A keyword's or a config dict's value as JSON, as a config file would write it: bool, integer
// (anything with __index__), finite float, str or os.PathLike as a string, a list or tuple of
// those. The one conversion of Python values to options: a dict config and the keywords alike.
nlohmann::json json_of(const py::handle& v, const std::string& keyword) {
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>();
  if (py::hasattr(v, "__index__") && !py::isinstance<py::float_>(v)) {
    const py::object i = v.attr("__index__")();
    try {
      return i.cast<std::int64_t>();
    } catch (const py::cast_error&) {
      throw UsageError(keyword + " = " + py::repr(v).cast<std::string>() + ": out of range");
    }
  }
  if (py::isinstance<py::float_>(v)) {
    const double d = v.cast<double>();
    if (!std::isfinite(d))  // a JSON file cannot hold it either
      throw UsageError(keyword + " = " + py::repr(v).cast<std::string>() + ": expected a finite number");
    return d;
  }
  if (py::isinstance<py::str>(v)) return v.cast<std::string>();
  if (py::hasattr(v, "__fspath__")) return py::module_::import("os").attr("fspath")(v).cast<std::string>();
  if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v)) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& e : v) a.push_back(json_of(e, keyword));
    return a;
  }
  throw UsageError(keyword + " = " + py::repr(v).cast<std::string>() +
                   ": expected a bool, number, string, path or list of them");
}

// The config over the preset, read as dgtrain reads --config: a file, or a dict as if it were the
// file's object, each value converted as a keyword's is (json_of; None as JSON's null). UsageError
// naming the key or the file, DataError when the file cannot be read.
void apply_config(const Config& c, train::TrainOptions& o) {
  if (const auto* file = std::get_if<std::filesystem::path>(&c)) {
    train::apply_config_file(o, *file, "config " + file->string());
    return;
  }
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [k, v] : std::get<py::dict>(c)) {
    if (!py::isinstance<py::str>(k))
      throw UsageError("config: key " + py::repr(k).cast<std::string>() + ": expected a string");
    const std::string key = py::str(k);
    j[key] = v.is_none() ? nlohmann::json(nullptr) : json_of(v, "config: " + key);
  }
  train::apply_json(o, j, "config");
}

const train::SampleKeyword* keyword_entry(std::string_view k) {
  for (const auto& e : train::sample_keywords())
    if (e.keyword == k) return &e;
  return nullptr;
}

// inputs (dgtrain's, docs/dgtrain.md#input-ablations) and camera=False, which drops the camera.
void set_inputs(const Given& g, train::TrainOptions& o) {
  if (g.camera.value_or(true)) return;
  if (g.find("inputs") && o.uses_camera())
    throw UsageError("camera=False contradicts inputs='" + train::name_of(o.inputs) + "' (give one of them)");
  o.inputs = o.uses_route() ? train::Inputs::kRoute : train::Inputs::kNone;
}

// The keyword arguments given, over the preset and config as dgtrain's flags go over them, each
// read as its field's key in a config file.
void apply_given(const Given& g, train::TrainOptions& o) {
  for (const auto& [keyword, field, value] : g.fields) {
    if (keyword == "history_points") continue;  // the samples' own (source_options): any kinematics
    train::apply_json(o, nlohmann::json{{std::string(field), value}}, "keyword " + keyword);
  }
  set_inputs(g, o);
}

}  // namespace

Given given_of(const py::kwargs& kwargs) {
  Given g;
  for (const auto& [k, v] : kwargs) {
    const std::string keyword = py::str(k);
    if (v.is_none()) continue;  // the preset's value
    if (keyword == "camera") {
      if (!py::isinstance<py::bool_>(v))
        throw UsageError("camera = " + py::repr(v).cast<std::string>() + ": expected a bool");
      g.camera = v.cast<bool>();
      continue;
    }
    const train::SampleKeyword* entry = keyword_entry(keyword);
    if (!entry) {
      std::string names = "camera";
      for (const auto& e : train::sample_keywords()) names += ", " + std::string(e.keyword);
      throw UsageError("unknown keyword argument '" + keyword + "' (expected one of: " + names + ")");
    }
    g.fields.push_back({keyword, entry->field, json_of(v, keyword)});
  }
  return g;
}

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
  if (const nlohmann::json* p = a.given.find("history_points")) {  // given: kept whatever the kinematics
    // the range is the sample layer's history_rule, checked when the samples are built
    if (!p->is_number_integer() || std::abs(p->get<std::int64_t>()) > 1'000'000)
      throw UsageError("history_points = " + p->dump() + ": expected an integer");
    so.history_points = static_cast<int>(p->get<std::int64_t>());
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
