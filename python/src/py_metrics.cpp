// dgkit.evaluate and dgkit.compare, predictions in and out: the metrics of dgeval ade and
// dgeval compare, same code, same JSON.
#include <cmath>
#include <numbers>

#include "bindings.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/metrics/ade.hpp"
#include "dgkit/metrics/ade_json.hpp"
#include "dgkit/metrics/compare.hpp"
#include "dgkit/metrics/predictions.hpp"

namespace dgkit::python {

namespace {

constexpr const char* kMemory = "<memory>";

// A column of a predictions dict as a list of Python objects (arrays and lists alike).
py::list column(const py::dict& d, const char* key, std::size_t& n) {
  if (!d.contains(key))
    throw UsageError(std::string("predictions: missing key '") + key +
                     "' (expected sequence, index, t, x, y[, mode, prob])");
  py::list l = py::module_::import("builtins").attr("list")(d[key]);
  if (n == SIZE_MAX) n = l.size();
  if (l.size() != n)
    throw UsageError(std::string("predictions: '") + key + "' has " + std::to_string(l.size()) + " values, expected " +
                     std::to_string(n));
  return l;
}

metrics::Predictions from_dict(const py::dict& d) {
  std::size_t n = SIZE_MAX;
  const py::list seq = column(d, "sequence", n), idx = column(d, "index", n), t = column(d, "t", n),
                 x = column(d, "x", n), y = column(d, "y", n);
  const bool modes = d.contains("mode") || d.contains("prob");
  if (modes && !(d.contains("mode") && d.contains("prob")))
    throw UsageError("predictions: 'mode' and 'prob' go together");
  const py::list mode = modes ? column(d, "mode", n) : py::list(), prob = modes ? column(d, "prob", n) : py::list();
  metrics::PredictionsBuilder b("<predictions dict>", modes);
  for (std::size_t i = 0; i < n; ++i)
    b.add(py::str(seq[i]), idx[i].cast<std::int64_t>(), modes ? mode[i].cast<std::int64_t>() : 0,
          modes ? prob[i].cast<double>() : 1.0, t[i].cast<double>(), x[i].cast<double>(), y[i].cast<double>(),
          std::int64_t(i) + 1);
  return b.finish();
}

py::dict to_dict(const metrics::Predictions& p) {
  std::vector<std::string> seq;
  std::vector<std::int64_t> idx, mode;
  std::vector<double> t, x, y, prob;
  for (const auto& s : p.samples)
    for (const auto& q : s.points) {
      seq.push_back(s.sequence), idx.push_back(s.index), mode.push_back(s.mode), prob.push_back(s.prob);
      t.push_back(q.t), x.push_back(q.x), y.push_back(q.y);
    }
  const py::module_ np = py::module_::import("numpy");
  py::dict d;
  d["sequence"] = np.attr("array")(seq, "str");
  d["index"] = py::array_t<std::int64_t>(py::ssize_t(idx.size()), idx.data());
  d["t"] = py::array_t<double>(py::ssize_t(t.size()), t.data());
  d["x"] = py::array_t<double>(py::ssize_t(x.size()), x.data());
  d["y"] = py::array_t<double>(py::ssize_t(y.size()), y.data());
  if (p.has_modes) {
    d["mode"] = py::array_t<std::int64_t>(py::ssize_t(mode.size()), mode.data());
    d["prob"] = py::array_t<double>(py::ssize_t(prob.size()), prob.data());
  }
  return d;
}

}  // namespace

std::shared_ptr<const Dataset> dataset_of(const py::object& ds) {
  if (py::isinstance<PyDataset>(ds)) return ds.cast<const PyDataset&>().ds;
  return read_for_python(ds.cast<std::filesystem::path>(), "", false, false);  // as dgeval reads it
}

std::string dataset_name(const py::object& ds) {
  if (py::isinstance<PyDataset>(ds)) return ds.cast<const PyDataset&>().path;
  return ds.cast<std::filesystem::path>().string();
}

std::pair<metrics::Predictions, std::string> predictions_of(const py::object& p, const Dataset& ds,
                                                            const FutureOptions& future) {
  if (py::isinstance<py::dict>(p)) return {from_dict(p.cast<py::dict>()), kMemory};
  if (py::isinstance<py::str>(p) && p.cast<std::string>() == "cv")
    return {metrics::predict_constant_velocity(ds, future), "baseline cv"};
  const auto path = p.cast<std::filesystem::path>();
  require_exists(path, "predictions file");
  py::gil_scoped_release unlocked;
  return {metrics::read_predictions(path), path.string()};
}

namespace {

// predictions: a path, a dict of columns, or "cv".

struct EvalArgs {
  std::string by = "none", mask = "valid", minade = "argoverse", miss = "fde";
  double miss_threshold = 2.0, turn_deg = 15.0;
  int bootstrap = 0;
  std::uint64_t seed = 1;
  int points = 16;
  double horizon_s = 3.0, max_gap_s = 0.3, t_tolerance = 1e-3;
  std::string interval = "block", grid = "dgkit";
  double block_s = 0.0;
  std::vector<std::string> tags;  // by = "tag": frame tags files (dgeval --tags)
};

// name = value: expected the table's names.
template <class E, std::size_t N>
E parse_name(const EnumTable<E, N>& table, const char* field, const std::string& v) {
  E out;
  if (!table.parse(v, out))
    throw UsageError(std::string(field) + ": expected " + table.choices() + ", got '" + v + "'");
  return out;
}

// The same mapping as dgeval's to_eval_options.
metrics::EvalOptions eval_options(const EvalArgs& a) {
  metrics::EvalOptions eo;
  eo.future = future_options(a.points, a.horizon_s, a.max_gap_s);
  eo.t_tolerance_s = a.t_tolerance;
  if (!metrics::parse_group_by(a.by, eo.by))
    throw UsageError("by: expected " + metrics::kGroupBys.choices() + ", got '" + a.by + "'");
  if (!a.tags.empty()) eo.tags = std::make_shared<const metrics::TagTable>(metrics::read_tags(a.tags));
  if (!metrics::parse_mask(a.mask, eo.mask)) throw UsageError("mask: expected valid or l5kit, got '" + a.mask + "'");
  if (a.minade != "argoverse" && a.minade != "nuscenes")
    throw UsageError("minade: expected argoverse or nuscenes, got '" + a.minade + "'");
  if (a.miss != "fde" && a.miss != "max") throw UsageError("miss: expected fde or max, got '" + a.miss + "'");
  eo.minade = a.minade == "nuscenes" ? metrics::MinAde::kNuscenes : metrics::MinAde::kArgoverse;
  eo.miss = a.miss == "max" ? metrics::Miss::kMax : metrics::Miss::kFde;
  eo.miss_threshold_m = a.miss_threshold;
  eo.turn_threshold_rad = a.turn_deg * std::numbers::pi / 180.0;
  eo.bootstrap = a.bootstrap;
  eo.seed = a.seed;
  eo.interval = parse_name(metrics::kIntervalMethods, "interval", a.interval);
  eo.grid = parse_name(metrics::kGrids, "grid", a.grid);
  eo.block_s = a.block_s;
  throw_if_invalid(eo.check());
  return eo;
}

// compare's **options: the keywords of evaluate (but by, which compare sets to env).
EvalArgs eval_args_of(const py::kwargs& kw) {
  EvalArgs a;
  for (const auto& [key, value] : kw) {
    const auto k = key.cast<std::string>();
    if (k == "mask")
      a.mask = value.cast<std::string>();
    else if (k == "minade")
      a.minade = value.cast<std::string>();
    else if (k == "miss")
      a.miss = value.cast<std::string>();
    else if (k == "miss_threshold")
      a.miss_threshold = value.cast<double>();
    else if (k == "turn_deg")
      a.turn_deg = value.cast<double>();
    else if (k == "bootstrap")
      a.bootstrap = value.cast<int>();
    else if (k == "seed")
      a.seed = value.cast<std::uint64_t>();
    else if (k == "future_points")
      a.points = value.cast<int>();
    else if (k == "horizon_s")
      a.horizon_s = value.cast<double>();
    else if (k == "max_gap_s")
      a.max_gap_s = value.cast<double>();
    else if (k == "t_tolerance")
      a.t_tolerance = value.cast<double>();
    else if (k == "interval")
      a.interval = value.cast<std::string>();
    else if (k == "grid")
      a.grid = value.cast<std::string>();
    else if (k == "block_s")
      a.block_s = value.cast<double>();
    else
      throw UsageError("compare: unknown option '" + k + "' (expected the keywords of dgkit.evaluate but by)");
  }
  return a;
}

// A run as "METHOD,DATASET,PRED.csv[+PRED2.csv...]" or (method, dataset, predictions) where
// predictions is a path or a list of paths, one per seed.
metrics::RunSpec run_of(const py::handle& r) {
  if (py::isinstance<py::str>(r)) return metrics::parse_run_spec(r.cast<std::string>());
  const auto t = r.cast<py::sequence>();
  if (t.size() != 3) throw UsageError("compare: a run is 'METHOD,DATASET,PRED.csv' or (method, dataset, predictions)");
  metrics::RunSpec spec{t[0].cast<std::string>(), py::str(t[1]).cast<std::string>(), {}, {}};
  if (py::isinstance<py::str>(t[2]) || py::hasattr(t[2], "__fspath__")) {
    spec.seed_files = {py::str(t[2]).cast<std::string>()};
  } else {
    for (const auto& f : t[2].cast<py::sequence>()) spec.seed_files.push_back(py::str(f).cast<std::string>());
  }
  if (spec.seed_files.empty()) throw UsageError("compare: run '" + spec.method + "' has no predictions file");
  spec.predictions = spec.seed_files.front();
  return spec;
}

py::object compare(const py::sequence& runs, const std::string& metric, const std::vector<std::string>& train_env,
                   const std::string& vs, const py::kwargs& kw) {
  metrics::EvalOptions eo = eval_options(eval_args_of(kw));
  if (!vs.empty() && eo.bootstrap == 0) eo.bootstrap = 1000;  // as dgeval compare --vs
  std::vector<metrics::RunSpec> specs;
  for (const auto& r : runs) specs.push_back(run_of(r));
  std::string text;
  {
    py::gil_scoped_release unlocked;
    const auto table = metrics::compare_runs(specs, eo, metric, {train_env.begin(), train_env.end()}, vs);
    text = metrics::render_table(table, metrics::TableFormat::kJson);
  }
  return py::module_::import("json").attr("loads")(text);
}

py::object evaluate(const py::object& ds_arg, const py::object& preds_arg, const EvalArgs& a) {
  const metrics::EvalOptions eo = eval_options(a);
  const auto ds = dataset_of(ds_arg);
  auto [preds, name] = predictions_of(preds_arg, *ds, eo.future);
  const std::string ds_name = dataset_name(ds_arg);
  std::string text;
  {
    py::gil_scoped_release unlocked;  // no Python objects in here
    text = metrics::ade_json(metrics::evaluate(*ds, preds, eo), eo, ds_name, name).dump();
  }
  return py::module_::import("json").attr("loads")(text);
}

}  // namespace

void bind_metrics(py::module_& m) {
  m.def(
      "evaluate",
      [](const py::object& ds, const py::object& predictions, const std::string& by, const std::string& mask,
         const std::string& minade, const std::string& miss, double miss_threshold, double turn_deg, int bootstrap,
         std::uint64_t seed, int future_points, double horizon_s, double max_gap_s, double t_tolerance,
         const std::string& interval, double block_s, const std::string& grid, const std::vector<std::string>& tags) {
        return evaluate(ds, predictions,
                        {by, mask, minade, miss, miss_threshold, turn_deg, bootstrap, seed, future_points, horizon_s,
                         max_gap_s, t_tolerance, interval, grid, block_s, tags});
      },
      py::arg("dataset"), py::arg("predictions"), py::kw_only(), py::arg("by") = "none", py::arg("mask") = "valid",
      py::arg("minade") = "argoverse", py::arg("miss") = "fde", py::arg("miss_threshold") = 2.0,
      py::arg("turn_deg") = 15.0, py::arg("bootstrap") = 0, py::arg("seed") = 1, py::arg("future_points") = 16,
      py::arg("horizon_s") = 3.0, py::arg("max_gap_s") = 0.3, py::arg("t_tolerance") = 1e-3,
      py::arg("interval") = "block", py::arg("block_s") = 0.0, py::arg("grid") = "dgkit",
      py::arg("tags") = std::vector<std::string>{},
      R"(Scores predictions as `dgeval --ade --format json` does and returns that document as a dict.

dataset: a dgkit.Dataset or a dataset folder. predictions: a predictions CSV path
(sequence,index,t,x,y[,mode,prob]), a dict of equal-length columns with those keys, or "cv"
(the constant-velocity baseline). Options as dgeval's flags: by (none|env|sequence|turn|tag;
tag: by the frame tags of tags, a list of CSV files as dgeval --tags, e.g. dgsynth's scene.csv), mask
(valid|l5kit), minade (argoverse|nuscenes), miss (fde|max), miss_threshold (m), turn_deg,
bootstrap (resamples for 95 % intervals; 0 none), seed, interval (block: contiguous blocks within
sequences, sequences as clusters; iid: frames one by one), block_s (0: the horizon or longer),
grid (dgkit | paper: the authors' t = 0 .. 2.8125 s), future_points, horizon_s, max_gap_s,
t_tolerance (s). Raises dgkit.DataError naming the file (or the dict row) and line.)");
  m.def("compare", &compare, py::arg("runs"), py::kw_only(), py::arg("metric") = "ade",
        py::arg("train_env") = std::vector<std::string>{}, py::arg("vs") = "",
        R"(The cross-domain table of `dgeval compare --format json`, as a dict.

runs: "METHOD,DATASET,PRED.csv" strings (seeds: "PRED1.csv+PRED2.csv") or (method, dataset,
predictions) tuples, predictions a path or a list of paths, one per training seed. metric (ade,
fde, ...), train_env (marked domains), vs (a reference method: every other method's paired
difference to it per domain, 1000 resamples unless bootstrap says otherwise); **options: the
keywords of dgkit.evaluate but by.)");
  m.def(
      "predict_constant_velocity",
      [](const py::object& ds, int future_points, double horizon_s) {
        return to_dict(
            metrics::predict_constant_velocity(*dataset_of(ds), future_options(future_points, horizon_s, 0.3)));
      },
      py::arg("dataset"), py::arg("future_points") = 16, py::arg("horizon_s") = 3.0,
      "The constant-velocity baseline (x = v t in the ego frame) for every frame, as a predictions dict.");
  m.def(
      "read_predictions",
      [](const std::filesystem::path& p) {
        require_exists(p, "predictions file");
        return to_dict(metrics::read_predictions(p));
      },
      py::arg("path"), "Reads and validates a predictions CSV into a dict of columns.");
  m.def(
      "write_predictions",
      [](const std::filesystem::path& p, const py::dict& d) { metrics::write_predictions(p, from_dict(d)); },
      py::arg("path"), py::arg("predictions"),
      "Validates a predictions dict and writes it as CSV (atomically: a temporary file, then a rename).");
}

}  // namespace dgkit::python
