// dgkit.Samples: the training samples dgtrain trains on (dgkit::sample), as NumPy arrays.
#include <cmath>
#include <variant>

#include "bindings.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/sample/draw.hpp"
#include "dgkit/sample/image.hpp"
#include "dgkit/sample/source.hpp"
#include "dgkit/train/sample_options.hpp"
#include "pooled_array.hpp"
#include "samples_options.hpp"

namespace dgkit::python {

namespace {

struct PySamples {
  std::shared_ptr<const sample::DataSource> src;
  std::uint64_t epoch = 0;
  bool uint8 = false;  // images as the 8-bit planes (value * 255 of the float input)
};

PySamples make(const SampleArgs& a) {
  if (a.split != "train" && a.split != "validation")
    throw UsageError("split: expected 'train' or 'validation', got '" + a.split + "'");
  if (a.image_dtype != "float32" && a.image_dtype != "uint8")
    throw UsageError("image_dtype: expected 'float32' or 'uint8', got '" + a.image_dtype + "'");
  const train::TrainOptions o = train_options(a);
  const sample::SourceOptions so = source_options(a, o);
  if (a.paths.empty()) throw UsageError("path: no dataset given");
  std::vector<std::shared_ptr<const Dataset>> ds;
  for (const auto& p : a.paths) ds.push_back(read_for_python(p, o.poses, false, so.camera));
  py::gil_scoped_release unlocked;
  return {std::make_shared<const sample::DataSource>(
              std::move(ds), so, a.all_frames, a.split == "train" ? sample::Split::kTrain : sample::Split::kValidation),
          0, a.image_dtype == "uint8"};
}

// The jitter draw of sample i in an epoch (the same pair always gives the same crop).
std::uint64_t draw_of(const PySamples& s, std::size_t i) {
  return sample::mix64(sample::mix64(s.epoch + 0x5eedULL) ^ std::uint64_t(i));
}

py::dict item(const PySamples& s, std::int64_t index) {
  const auto& src = *s.src;
  const std::size_t i = position(index, src.samples().size());
  const auto& o = src.options();
  const py::ssize_t k = py::ssize_t(src.times().size());
  const std::vector<py::ssize_t> shape{src.channels(), o.height, o.width};
  py::array image = s.uint8 ? py::array(pooled_array<std::uint8_t>(shape)) : py::array(pooled_array<float>(shape));
  py::array_t<float> future({k, py::ssize_t(2)}), heading(k), mask(k);
  void* img = image.mutable_data();
  float *xy = future.mutable_data(), *hd = heading.mutable_data(), *mk = mask.mutable_data();
  {
    py::gil_scoped_release unlocked;
    if (s.uint8)
      src.load_planes(i, static_cast<std::uint8_t*>(img), draw_of(s, i));
    else
      src.load_image(i, static_cast<float*>(img), draw_of(s, i));
    src.load_future(i, xy, hd, mk);
  }
  const auto& ref = src.samples()[i];
  const auto& seq = src.sequence(ref);
  py::dict d;
  d["image"] = image;
  d["speed"] = py::array_t<float>(std::vector<py::ssize_t>{}, std::vector<float>{src.speed(i)}.data());
  d["accel"] = py::array_t<float>(std::vector<py::ssize_t>{}, std::vector<float>{src.accel(i)}.data());
  if (const int p = src.options().history_points; p > 0)
    d["history"] = py::array_t<float>(std::vector<py::ssize_t>{2 * p}, src.history(i));
  d["future"] = future;
  d["heading"] = heading;
  d["mask"] = mask;
  d["env"] = ref.env;
  d["dataset"] = ref.part;
  d["sequence"] = seq.info.name;
  d["index"] = seq.frames[ref.frame].index;
  d["sample"] = i;
  return d;
}

template <class T>
py::array_t<T> as_array(const std::vector<T>& v, std::vector<py::ssize_t> shape) {
  py::array_t<T> a(shape);
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

py::dict batch(const PySamples& s, const std::vector<std::int64_t>& indices) {
  const auto& src = *s.src;
  std::vector<std::size_t> idx;
  for (auto i : indices) idx.push_back(position(i, src.samples().size()));
  sample::Batch b;
  std::vector<std::uint8_t> planes;
  {
    py::gil_scoped_release unlocked;
    b = sample::make_batch(src, idx, !s.uint8, sample::mix64(s.epoch + 0xba7cULL));
    if (s.uint8) {  // the draws make_batch uses, on the 8-bit planes
      planes.resize(src.image_bytes() * idx.size());
      for (std::size_t j = 0; j < idx.size(); ++j)
        src.load_planes(idx[j], planes.data() + src.image_bytes() * j,
                        sample::mix64(sample::mix64(s.epoch + 0xba7cULL) ^ sample::mix64(std::uint64_t(j))));
    }
  }
  const py::ssize_t n = b.n, k = b.k;
  const auto& o = src.options();
  py::dict d;
  if (s.uint8)
    d["image"] = as_array(planes, {n, src.channels(), o.height, o.width});
  else
    d["image"] = as_array(b.images, {n, b.channels, b.height, b.width});
  d["speed"] = as_array(b.speed, {n});
  d["accel"] = as_array(b.accel, {n});
  if (b.history_points > 0) d["history"] = as_array(b.history, {n, 2 * py::ssize_t(b.history_points)});
  d["future"] = as_array(b.future, {n, k, 2});
  d["heading"] = as_array(b.heading, {n, k});
  d["mask"] = as_array(b.mask, {n, k});
  d["env"] = as_array(b.env, {n});
  d["sample"] = as_array(b.sample, {n});
  std::vector<std::int64_t> frame, part;
  py::list names;
  for (std::size_t i : idx) {
    const auto& ref = src.samples()[i];
    const auto& seq = src.sequence(ref);
    frame.push_back(seq.frames[ref.frame].index);
    part.push_back(std::int64_t(ref.part));
    names.append(seq.info.name);
  }
  d["index"] = as_array(frame, {n});
  d["dataset"] = as_array(part, {n});
  d["sequence"] = py::module_::import("numpy").attr("array")(names, "str");
  return d;
}

void prefetch(const PySamples& s, const std::vector<std::int64_t>& indices) {
  const auto& src = *s.src;
  std::vector<std::size_t> idx;
  for (auto i : indices) idx.push_back(position(i, src.samples().size()));
  if (!src.options().camera) return;
  py::gil_scoped_release unlocked;
  for (std::size_t i : idx) {
    const auto& ref = src.samples()[i];
    const auto& seq = src.sequence(ref);
    sample::read_ahead(src.dataset(ref.part).image_path(seq, seq.frames[ref.frame]));
  }
}

py::array_t<std::int64_t> env_of(const PySamples& s) {
  const auto& refs = s.src->samples();
  py::array_t<std::int64_t> a(py::ssize_t(refs.size()));
  for (std::size_t i = 0; i < refs.size(); ++i) a.mutable_at(py::ssize_t(i)) = refs[i].env;
  return a;
}

py::list by_env(const PySamples& s) {
  py::list l;
  for (const auto& e : s.src->by_env())
    l.append(as_array(std::vector<std::int64_t>(e.begin(), e.end()), {py::ssize_t(e.size())}));
  return l;
}

}  // namespace

py::dict keyword_table() {
  py::dict d;
  for (const auto& e : train::sample_keywords()) d[py::str(std::string(e.keyword))] = std::string(e.field);
  return d;
}

void bind_samples(py::module_& m) {
  auto cls =
      py::class_<PySamples>(m, "Samples",
                            R"(The training samples of a dataset, built by the same C++ code as dgtrain's loader.

s[i] is a dict of NumPy arrays: image float32 (6, H, W) in [0, 1] (camera RGB, then route map
road/edges/route; (3, H, W) with inputs='camera', (0, H, W) with inputs='none'), speed float32 (), accel float32 () (m/s², the recent acceleration from past
frames: (v(t) - v(t - w)) / w, w = accel_window_s of the config or 0.5 s, as dgtrain computes it), future float32 (K, 2), heading float32 (K), mask float32
(K, 1 = valid), env (index into s.envs), sequence, index (frame), sample (= i); history float32
(2 P,) with history_points P > 0.)")
          .def(py::init([](const PathOrPaths& path, bool all_frames, bool full_future_only, const std::string& split,
                           const std::string& image_dtype, Opt<std::string> preset, Opt<Config> config,
                           const py::kwargs& kwargs) {
                 return make({as_list(path), given_of(kwargs), all_frames, full_future_only, split, image_dtype, preset,
                              config});
               }),
               py::arg("path"), py::kw_only(), py::arg("all_frames") = false, py::arg("full_future_only") = true,
               py::arg("split") = "train", py::arg("image_dtype") = "float32", py::arg("preset") = py::none(),
               py::arg("config") = py::none(),
               R"(path: dataset folder, or a list of them (trained on together: environments stay distinct,
a label found in several is qualified '<folder>/<env>'; s[i]['dataset'] says which).

preset, config: dgtrain's --preset and --config. preset: 'cpu-small' (the default), 'cpu' or
'paper'; config: a JSON file of TrainOptions fields (docs/dgtrain.md), or the same object as a
dict. The options are the preset's, then the config's, then every keyword argument that is not
None, in that order, as dgtrain applies --preset, --config and its flags; with a preset or config
they are then checked as dgtrain checks them. Samples(ds, preset=P) equals `dgtrain samples
--preset P` bit for bit. A keyword argument left None takes the preset's value (the defaults
below are cpu-small's). The keyword arguments besides camera are the TrainOptions fields the
samples depend on, Samples.keywords (keyword: field; the field's own name but width, height,
resolution and cache), each read as its field's key in a config file: a value of the wrong type
or out of range is a UsageError naming the keyword, an unknown keyword too. kinematics and
accel_window_s (dgtrain's) set the history and the acceleration as they do in dgtrain.

width, height: input size (px; 100 x 50). routemaps: None = the dataset's only
route-map set, a set name, or 'live' = crops rendered at load time from `map` (OSM or OpenDRIVE
file; with several datasets one for all or a list, one each) with
route source `route` (none|gt-future|graph|snapped; graph) at crop_width x crop_height (400 x 200), `resolution`
m/px (0.5); jitter_heading_deg / jitter_offset_m (0) perturb the crop pose (uniform, seeded by `seed` (0),
the sample and the epoch); strict_map (False): a drivable way referencing a node not in the map
is an error, else kept in part (s.warnings says so, as the tools warn); map_cache ('none'): the parsed-graph cache,
'auto' (next to each map) or a file, as the tools' --map-cache. poses: a pose set. camera=False zeroes the camera channels.
inputs: dgtrain's inputs, 'camera+route' (6 channels, the default), 'route' (= camera=False), 'camera' (the 3
camera channels; no route map read) or 'none' (image of 0 channels; no image file read).
all_frames: every frame (else those with a complete future, or any valid point when
full_future_only=False). split / val_fraction (0): dgtrain's hold-out split. future_points (16),
horizon_s (3.0), max_gap_s (0.3): the future. cache (True): keep decoded
inputs in memory (8-bit, up to 2 GiB). image_dtype: 'float32' (dgtrain's input, in [0, 1]) or
'uint8' (the same values * 255: a quarter of the bytes to move between processes;
image.float() / 255 gives the float32 input bit for bit). history_points P > 0: each sample also
has history float32 (2 P,): the speeds (m/s) then the heading changes yaw(t) - yaw(then) (rad,
left positive) at t - history_s * k / P, k = 1..P, from past frames (what dgtrain's kinematics
"history" gives the encoder; None: the preset's with kinematics "history", else 0). history_s (1.0).
turn_balance (True): the draw pools of draw() repeat each environment's
left and right turns up to its straight samples, as dgtrain does by default (its turn_balance).)")
          .def("__len__", [](const PySamples& s) { return s.src->samples().size(); })
          .def("__getitem__", &item, py::arg("i"))
          .def("batch", &batch, py::arg("indices"), "The samples stacked along a first axis (decoded on C++ threads).")
          .def(
              "draw",
              [](const PySamples& s, std::int64_t k, int batch_size, std::uint64_t seed, int rank, int world) {
                if (batch_size < 1 || world < 1 || rank < 0 || rank >= world)
                  throw UsageError("draw: batch_size >= 1 and 0 <= rank < world expected");
                const auto d = sample::batch_draw(*s.src, {batch_size, seed, rank, world}, k);
                return std::vector<std::int64_t>(d.begin(), d.end());
              },
              py::arg("k"), py::arg("batch_size"), py::arg("seed") = 0, py::arg("rank") = 0, py::arg("world") = 1,
              "The sample indices of training batch k, exactly as dgtrain's loader draws them with this batch size "
              "and seed (per environment batch_size // E, uniform with replacement from its turn-balanced pool).")
          .def(
              "preload",
              [](const PySamples& s, int threads) {
                py::gil_scoped_release unlocked;
                s.src->preload(threads);
              },
              py::arg("threads") = 0,
              "Decodes every sample into the cache on C++ threads (0 = all cores). DataLoader workers "
              "forked afterwards share it, so every epoch is served from memory.")
          .def("prefetch", &prefetch, py::arg("indices"),
               "Asks the kernel to start reading these samples' camera images (posix_fadvise WILLNEED) and "
               "returns at once, so a Dataset given a whole batch's indices (DataLoader's __getitems__) has "
               "its files read in parallel, not one at a time as the items decode. Each item reads its "
               "route-map crop ahead of its own camera decode. IndexError for an index out of range.")
          .def_property_readonly("image_dtype", [](const PySamples& s) { return s.uint8 ? "uint8" : "float32"; })
          .def(
              "set_epoch", [](PySamples& s, std::uint64_t e) { s.epoch = e; }, py::arg("epoch"),
              "Selects the jitter draw of the live crops (default 0).")
          .def_property_readonly("epoch", [](const PySamples& s) { return s.epoch; })
          .def_property_readonly("envs", [](const PySamples& s) { return s.src->envs(); })
          .def_property_readonly("env_of", &env_of, "Environment index of every sample.")
          .def_property_readonly("by_env", &by_env, "Sample indices of each environment.")
          .def_property_readonly("warnings", [](const PySamples& s) { return s.src->warnings(); })
          .def_property_readonly("routemap_set", [](const PySamples& s) { return s.src->routemap_set(); })
          .def_property_readonly("future_times", [](const PySamples& s) { return s.src->times(); })
          .def_property_readonly("shape",
                                 [](const PySamples& s) {
                                   return py::make_tuple(s.src->channels(), s.src->options().height,
                                                         s.src->options().width);
                                 })
          .def("__repr__", [](const PySamples& s) {
            std::string roots;
            for (std::size_t p = 0; p < s.src->parts(); ++p)
              roots += (p ? "', '" : "") + s.src->dataset(p).root.string();
            return "<dgkit.Samples " + std::to_string(s.src->samples().size()) + " samples of '" + roots +
                   "', route maps '" + s.src->routemap_set() + "'>";
          });
  cls.attr("keywords") = keyword_table();
}

}  // namespace dgkit::python
