// dgkit.open_dataset and the Dataset class: frames, images and ground-truth futures.
#include <cstring>
#include <optional>
#include <set>

#include "bindings.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/sample/image.hpp"

namespace dgkit::python {

std::shared_ptr<const Dataset> read_for_python(const std::filesystem::path& dir, const std::string& poses,
                                               bool verify_checksums, bool check_images) {
  require_exists(dir, "dataset");
  ReadOptions ro;
  ro.verify_checksums = verify_checksums;
  ro.check_images = check_images;
  py::gil_scoped_release unlocked;
  auto ds = std::make_shared<Dataset>(read_dataset(dir, ro));
  if (!poses.empty()) *ds = apply_pose_set(std::move(*ds), poses);
  return ds;
}

namespace {

PyDataset open(const std::filesystem::path& dir, const std::optional<std::string>& poses, bool verify,
               bool check_images, int points, double horizon_s, double max_gap_s) {
  PyDataset d;
  d.future = future_options(points, horizon_s, max_gap_s);
  d.times = query_times(d.future);
  d.ds = read_for_python(dir, poses.value_or(""), verify, check_images);
  d.path = dir.string();
  for (std::size_t s = 0; s < d.ds->sequences.size(); ++s)
    for (std::size_t f = 0; f < d.ds->sequences[s].frames.size(); ++f) d.flat.emplace_back(s, f);
  return d;
}

// The samples' reader (sample/image.hpp): cv::imread's RGB pixels, PNGs decoded faster.
py::array_t<std::uint8_t> read_rgb(const std::filesystem::path& file) {
  sample::RgbImage rgb;
  {
    py::gil_scoped_release unlocked;
    sample::read_rgb(file, rgb);
  }
  py::array_t<std::uint8_t> out({rgb.height, rgb.width, 3});
  std::memcpy(out.mutable_data(), rgb.pixels.data(), rgb.pixels.size());
  return out;
}

py::dict item(const PyDataset& d, std::int64_t i) {
  const auto [si, fi] = d.flat[position(i, d.flat.size())];
  const Sequence& seq = d.ds->sequences[si];
  const Frame& f = seq.frames[fi];
  const auto fut = future_of(seq, fi, d.times, d.future.max_gap_s);
  const py::ssize_t k = py::ssize_t(fut.size());
  py::array_t<double> xy({k, py::ssize_t(2)}), heading(k), t(k);
  py::array_t<bool> valid(k);
  for (py::ssize_t j = 0; j < k; ++j) {
    const auto& p = fut[std::size_t(j)];
    xy.mutable_at(j, 0) = p.valid ? p.x : 0.0;
    xy.mutable_at(j, 1) = p.valid ? p.y : 0.0;
    heading.mutable_at(j) = p.valid ? p.yaw : 0.0;
    t.mutable_at(j) = p.t;
    valid.mutable_at(j) = p.valid;
  }
  py::dict out;
  out["sequence"] = seq.info.name;
  out["index"] = f.index;
  out["t_ns"] = f.t_ns;
  out["env"] = seq.info.env;
  out["speed"] = f.speed;
  out["image"] = read_rgb(d.ds->image_path(seq, f));
  out["future"] = xy;
  out["future_valid"] = valid;
  out["future_heading"] = heading;
  out["future_t"] = t;
  return out;
}

template <class T, class Get>
py::array_t<T> column(const PyDataset& d, Get get) {
  py::array_t<T> a(py::ssize_t(d.flat.size()));
  for (std::size_t r = 0; r < d.flat.size(); ++r) {
    const Sequence& s = d.ds->sequences[d.flat[r].first];
    a.mutable_at(py::ssize_t(r)) = get(s, s.frames[d.flat[r].second]);
  }
  return a;
}

template <class Get>
py::object str_column(const PyDataset& d, Get get) {
  py::list l;
  for (const auto& [si, fi] : d.flat) l.append(get(d.ds->sequences[si], d.ds->sequences[si].frames[fi]));
  return py::module_::import("numpy").attr("array")(l, "str");
}

py::dict frames_table(const PyDataset& d) {
  using S = Sequence;
  using F = Frame;
  py::dict t;
  t["sequence"] = str_column(d, [](const S& s, const F&) { return s.info.name; });
  t["index"] = column<std::int64_t>(d, [](const S&, const F& f) { return f.index; });
  t["t_ns"] = column<std::int64_t>(d, [](const S&, const F& f) { return f.t_ns; });
  t["x"] = column<double>(d, [](const S&, const F& f) { return f.p.x(); });
  t["y"] = column<double>(d, [](const S&, const F& f) { return f.p.y(); });
  t["z"] = column<double>(d, [](const S&, const F& f) { return f.p.z(); });
  t["roll"] = column<double>(d, [](const S&, const F& f) { return f.roll; });
  t["pitch"] = column<double>(d, [](const S&, const F& f) { return f.pitch; });
  t["yaw"] = column<double>(d, [](const S&, const F& f) { return f.yaw; });
  t["vx"] = column<double>(d, [](const S&, const F& f) { return f.v.x(); });
  t["vy"] = column<double>(d, [](const S&, const F& f) { return f.v.y(); });
  t["vz"] = column<double>(d, [](const S&, const F& f) { return f.v.z(); });
  t["speed"] = column<double>(d, [](const S&, const F& f) { return f.speed; });
  t["lat"] = column<double>(d, [](const S&, const F& f) { return f.geo.lat; });
  t["lon"] = column<double>(d, [](const S&, const F& f) { return f.geo.lon; });
  t["alt"] = column<double>(d, [](const S&, const F& f) { return f.geo.alt; });
  t["image"] = str_column(d, [](const S&, const F& f) { return f.image; });
  t["env"] = str_column(d, [](const S& s, const F&) { return s.info.env; });
  return t;
}

py::list sequences(const PyDataset& d) {
  py::list l;
  for (const auto& s : d.ds->sequences) {
    py::dict e;
    e["name"] = s.info.name;
    e["env"] = s.info.env;
    e["frames"] = s.frames.size();
    e["source"] = s.info.source;
    l.append(e);
  }
  return l;
}

std::vector<std::string> envs(const PyDataset& d) {
  std::set<std::string> e;
  for (const auto& s : d.ds->sequences) e.insert(s.info.env);
  return {e.begin(), e.end()};
}

}  // namespace

void bind_dataset(py::module_& m) {
  py::class_<PyDataset>(m, "Dataset",
                        "A validated dgkit dataset (docs/format.md). len() frames over all sequences, in "
                        "manifest order; ds[i] one frame as a dict.")
      .def("__len__", [](const PyDataset& d) { return d.flat.size(); })
      .def("__getitem__", &item, py::arg("i"),
           "Frame i: sequence, index, t_ns, env, speed (m/s), image (H x W x 3 uint8 RGB, as stored), "
           "future (K x 2 float64, ego frame: x forward, y left, metres; 0 where invalid), future_valid "
           "(K bool), future_heading (K float64, rad relative to the current heading), future_t (K, s).")
      .def_property_readonly(
          "frames",
          [](PyDataset& d) {
            if (!d.frames_cache) d.frames_cache = frames_table(d);
            return d.frames_cache;
          },
          "frames.csv as a dict of NumPy arrays, one per column (strings as str arrays).")
      .def_property_readonly("root", [](const PyDataset& d) { return d.ds->root.string(); })
      .def_property_readonly("path", [](const PyDataset& d) { return d.path; })
      .def_property_readonly("envs", &envs, "Environment labels, sorted.")
      .def_property_readonly("sequences", &sequences, "One dict per sequence: name, env, frames, source.")
      .def_property_readonly(
          "origin",
          [](const PyDataset& d) {
            const auto& o = d.ds->manifest.origin;
            return py::make_tuple(o.lat, o.lon, o.alt);
          },
          "The dataset frame's origin (lat, lon, alt).")
      .def_property_readonly(
          "future_times", [](const PyDataset& d) { return d.times; }, "Query times (s).")
      .def("__repr__", [](const PyDataset& d) {
        return "<dgkit.Dataset '" + d.path + "': " + std::to_string(d.flat.size()) + " frames, " +
               std::to_string(d.ds->sequences.size()) + " sequences>";
      });
  m.def("open_dataset", &open, py::arg("path"), py::arg("poses") = py::none(), py::arg("verify_checksums") = true,
        py::arg("check_images") = true, py::arg("future_points") = 16, py::arg("horizon_s") = 3.0,
        py::arg("max_gap_s") = 0.3,
        R"(Opens and validates a dgkit dataset as `dgconvert validate` does.

path: the dataset folder. poses: a pose set name (DATASET/poses/<name>/) whose poses replace
frames.csv's. verify_checksums / check_images: as dgconvert validate. future_points, horizon_s,
max_gap_s: the ground-truth future (query times t_k = horizon_s * k / future_points).

Raises FileNotFoundError for a missing folder, dgkit.DataError (file, line) for invalid data,
dgkit.UsageError for bad options.)");
}

}  // namespace dgkit::python
