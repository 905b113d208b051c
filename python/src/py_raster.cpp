// dgkit.raster: road maps and ego-centred route-map crops (dgraster's renderer).
#include <cmath>
#include <cstring>
#include <optional>
#if defined(__SSE__)
#include <xmmintrin.h>
#endif

#include "bindings.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/text.hpp"
#include "dgkit/map/graph.hpp"
#include "dgkit/map/load.hpp"
#include "dgkit/rasterize/raster.hpp"
#include "dgkit/rasterize/scene.hpp"
#include "dgkit/rasterize/surface.hpp"

namespace dgkit::python {

namespace {

// A road map read once into a local frame, with its surface and scene for repeated crops.
struct PyMap {
  std::string file;
  LocalFrame frame;
  map::RoadGraph graph;
  std::unique_ptr<rasterize::Scene> scene;
};

// A RuntimeWarning (an exception when warnings are errors).
void warn(const std::string& message) {
  if (PyErr_WarnEx(PyExc_RuntimeWarning, message.c_str(), 1) < 0) throw py::error_already_set();
}

// map_cache: "none" (parse the map), "auto" (the cache file next to it) or a cache file, as the
// tools' --map-cache (map::load_map: "" is a UsageError); a cache that cannot be used, and what a cut extract lacks,
// are Python warnings (the tools' warnings, word for word), never errors.
std::shared_ptr<PyMap> load(const std::filesystem::path& file, FrameKind kind, const GeoPoint& origin, bool strict,
                            const std::string& map_cache = "none") {
  require_exists(file, "map");
  auto m = std::shared_ptr<PyMap>(new PyMap{file.string(), LocalFrame(kind, origin), {}, nullptr});
  map::MapLoad how;
  how.map = file;
  how.options.strict = strict;
  how.cache = map_cache;
  map::LoadedMap loaded;
  {
    py::gil_scoped_release unlocked;
    loaded = map::load_map(how, m->frame);
    m->graph = std::move(loaded.graph);
    m->scene = std::make_unique<rasterize::Scene>(m->graph);
  }
  if (!loaded.cache_note.empty()) warn("map_cache: " + loaded.cache_note);
  for (const std::string& w : loaded.warnings) warn(w);
  return m;
}

std::shared_ptr<PyMap> load_py(const std::filesystem::path& file, std::optional<std::vector<double>> origin,
                               py::object dataset, bool strict, std::optional<std::filesystem::path> map_cache,
                               std::optional<bool> strict_map) {
  // strict_map is the tools' (--strict-map) and dgkit.Samples' name; strict the first spelling here.
  if (strict_map && strict && !*strict_map) throw UsageError("strict=True and strict_map=False: give one of them");
  strict = strict_map.value_or(strict);
  const std::string cache = map_cache ? map_cache->string() : "none";
  if (origin && !dataset.is_none()) throw UsageError("give origin or dataset, not both");
  if (dataset.is_none()) {
    if (!origin) throw UsageError("load_map needs origin=(lat, lon[, alt]) or dataset=DATASET");
    const auto& o = *origin;
    if (o.size() < 2 || o.size() > 3) throw UsageError("origin: expected (lat, lon) or (lat, lon, alt)");
    return load(file, FrameKind::kEnuWgs84, {o[0], o[1], o.size() == 3 ? o[2] : 0.0}, strict, cache);
  }
  std::shared_ptr<const Dataset> ds;
  if (py::isinstance<PyDataset>(dataset))
    ds = dataset.cast<const PyDataset&>().ds;
  else
    ds = read_for_python(dataset.cast<std::filesystem::path>(), "", false, false);
  return load(file, ds->manifest.frame, ds->manifest.origin, strict, cache);
}

rasterize::CropOptions crop_options(int width, int height, double resolution, double ego_u, double ego_v,
                                    double route_width, double edge_width, int subsamples) {
  rasterize::CropOptions c;
  c.width = width;
  c.height = height;
  c.resolution = resolution;
  c.ego_u = ego_u;
  c.ego_v = ego_v;
  c.route_width_m = route_width;
  c.edge_width_px = edge_width;
  c.subsamples = subsamples;
  throw_if_invalid(c.check());
  return c;
}

py::array_t<std::uint8_t> render(const PyMap& m, const map::Pose2& pose, const rasterize::CropOptions& c) {
  rasterize::CropImage img;
  {
    py::gil_scoped_release unlocked;
#if defined(__SSE__)
    const unsigned int csr = _mm_getcsr();
#endif
    rasterize::set_denormal_flags_for_this_thread();
    rasterize::Rasterizer r(*m.scene, c);
    r.render(pose, {}, img);
#if defined(__SSE__)
    _mm_setcsr(csr);
#endif
  }
  py::array_t<std::uint8_t> out({img.height, img.width, 3});
  std::memcpy(out.mutable_data(), img.pixels.data(), img.pixels.size());
  return out;
}

// A pose argument must be a finite number, as dgraster crop's flags must (UsageError otherwise).
void require_finite(const char* name, double v) {
  if (!std::isfinite(v)) throw OptionError(name, text::format_double(v), "expected a finite number");
}

map::Pose2 pose_xy(double x, double y, double yaw) {
  require_finite("x", x);
  require_finite("y", y);
  require_finite("yaw", yaw);
  return {x, y, yaw};
}

map::Pose2 pose_at(const PyMap& m, double lat, double lon, double yaw) {
  require_finite("lat", lat);
  require_finite("lon", lon);
  require_finite("yaw", yaw);
  const Eigen::Vector3d p = m.frame.forward({lat, lon, m.frame.origin().alt});
  return {p.x(), p.y(), yaw};
}

#define DGKIT_CROP_ARGS                                                                                  \
  py::arg("width") = 400, py::arg("height") = 200, py::arg("resolution") = 0.5, py::arg("ego_u") = 0.25, \
  py::arg("ego_v") = 0.5, py::arg("route_width") = 3.0, py::arg("edge_width") = 1.5, py::arg("subsamples") = 4

}  // namespace

void bind_raster(py::module_& top) {
  py::module_ m = top.def_submodule("raster", "Road maps and route-map crops (dgraster's renderer).");
  py::class_<PyMap, std::shared_ptr<PyMap>>(m, "Map", "A road map read into a local ENU frame; crops reuse it.")
      .def_property_readonly("file", [](const PyMap& p) { return p.file; })
      .def_property_readonly("origin",
                             [](const PyMap& p) {
                               const auto& o = p.frame.origin();
                               return py::make_tuple(o.lat, o.lon, o.alt);
                             })
      .def_property_readonly("nodes", [](const PyMap& p) { return p.graph.nodes.size(); })
      .def_property_readonly("ways", [](const PyMap& p) { return p.graph.ways.size(); })
      .def_property_readonly("triangles", [](const PyMap& p) { return p.scene->stats().triangles; })
      .def_property_readonly(
          "stats",
          [](const PyMap& p) {
            const auto& s = p.graph.stats;
            py::dict d;
            d["nodes"] = s.nodes, d["ways"] = s.ways, d["highway_ways"] = s.highway_ways;
            d["drivable_ways"] = s.drivable_ways, d["missing_node_refs"] = s.missing_node_refs;
            d["ways_with_missing_nodes"] = s.ways_with_missing_nodes, d["ways_dropped"] = s.ways_dropped;
            return d;
          },
          "What reading the map found (counts of what a cut extract lacks).")
      .def(
          "crop",
          [](const PyMap& p, double lat, double lon, double yaw, int w, int h, double res, double eu, double ev,
             double rw, double ew,
             int ss) { return render(p, pose_at(p, lat, lon, yaw), crop_options(w, h, res, eu, ev, rw, ew, ss)); },
          py::arg("lat"), py::arg("lon"), py::arg("yaw"), DGKIT_CROP_ARGS,
          "Crop at (lat, lon) heading yaw (rad, ENU: 0 = east, counter-clockwise): H x W x 3 uint8.")
      .def(
          "crop_xy",
          [](const PyMap& p, double x, double y, double yaw, int w, int h, double res, double eu, double ev, double rw,
             double ew, int ss) { return render(p, pose_xy(x, y, yaw), crop_options(w, h, res, eu, ev, rw, ew, ss)); },
          py::arg("x"), py::arg("y"), py::arg("yaw"), DGKIT_CROP_ARGS,
          "Crop at frame coordinates (x east, y north, metres from the origin).")
      .def("__repr__", [](const PyMap& p) {
        return "<dgkit.raster.Map '" + p.file + "': " + std::to_string(p.graph.ways.size()) + " drivable ways>";
      });
  m.def("load_map", &load_py, py::arg("path"), py::arg("origin") = py::none(), py::arg("dataset") = py::none(),
        py::arg("strict") = false, py::arg("map_cache") = py::none(), py::arg("strict_map") = py::none(),
        R"(Reads an OSM map (.osm, .osm.bz2, .osm.gz, .pbf) or an OpenDRIVE map (.xodr) into the ENU
frame at origin=(lat, lon[, alt]), or into a dataset's frame (dataset= a dgkit.Dataset or its
folder); the road surface is built lazily, tile by tile, as crops reach it.
strict=True (or strict_map=True, the name the tools and dgkit.Samples use): a drivable way that
references a node missing from the file is a DataError.
map_cache='auto' (the file MAP.dgkit-graph next to the map) or a file name: the parsed road graph
is cached there, as `dgraster --map-cache` does (the same file serves both); a cache that
cannot be read or written is a RuntimeWarning, never an error.)");
  m.def(
      "crop",
      [](py::object map, double lat, double lon, double yaw, int w, int h, double res, double eu, double ev, double rw,
         double ew, int ss) {
        const auto c = crop_options(w, h, res, eu, ev, rw, ew, ss);
        require_finite("lat", lat);
        require_finite("lon", lon);
        const auto pm = py::isinstance<PyMap>(map)
                            ? map.cast<std::shared_ptr<PyMap>>()
                            : load(map.cast<std::filesystem::path>(), FrameKind::kEnuWgs84, {lat, lon, 0.0}, false);
        return render(*pm, pose_at(*pm, lat, lon, yaw), c);
      },
      py::arg("map"), py::arg("lat"), py::arg("lon"), py::arg("yaw"), DGKIT_CROP_ARGS,
      R"(Route-map crop at (lat, lon) with heading yaw (rad, ENU): H x W x 3 uint8, channels road,
road edges, route (empty here). map: a dgkit.raster.Map or an OSM path; with a path the map is
read with its frame at (lat, lon, 0), as `dgraster crop --map M --lat LAT --lon LON --yaw YAW
--route none` does, so the array equals that PNG.)");
}

}  // namespace dgkit::python
