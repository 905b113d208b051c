// bench_raster figure 5: setup and memory for one crop, and ms per crop, against map size.
// The maps are tiled copies of samples/osm/oxford.osm.bz2 (every node, way and relation, ids
// shifted per copy, positions shifted by the extract's extent), written as PBF with libosmium.
#include "bench_raster_mapsize.hpp"

#include <osmium/io/any_input.hpp>
#include <osmium/io/any_output.hpp>
#include <osmium/osm/node.hpp>
#include <osmium/osm/relation.hpp>
#include <osmium/osm/way.hpp>
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>

#include "dgkit/rasterize/frames.hpp"
#include "dgkit/map/cache.hpp"
#include "dgkit/rasterize/raster.hpp"
#include "dgkit/map/route.hpp"
#include "dgkit/rasterize/surface.hpp"

namespace dgkit::bench {

namespace {

using namespace dgkit::map;
using namespace dgkit::rasterize;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

double rss_mb() {
  long pages = 0, resident = 0;
  std::ifstream("/proc/self/statm") >> pages >> resident;
  return static_cast<double>(resident) * static_cast<double>(::sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

double peak_rss_mb() {
  rusage u{};
  ::getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

// Copy k of the extract: ids shifted by k * 1e10, positions by (i * dlon, j * dlat) degrees.
osmium::memory::Buffer shifted_copy(const osmium::memory::Buffer& all, std::int64_t k, double lon, double lat) {
  const std::int64_t off = k * 10'000'000'000LL;
  const auto shift = [off](std::int64_t id) { return id >= 0 ? id + off : id - off; };
  osmium::memory::Buffer copy(all.committed(), osmium::memory::Buffer::auto_grow::yes);
  copy.add_buffer(all);
  copy.commit();
  for (auto& n : copy.select<osmium::Node>()) {
    n.set_id(shift(n.id()));
    if (n.location().valid()) n.set_location(osmium::Location(n.location().lon() + lon, n.location().lat() + lat));
  }
  for (auto& w : copy.select<osmium::Way>()) {
    w.set_id(shift(w.id()));
    for (auto& nr : w.nodes()) nr.set_ref(shift(nr.ref()));
  }
  for (auto& r : copy.select<osmium::Relation>()) {
    r.set_id(shift(r.id()));
    for (auto& m : r.members()) m.set_ref(shift(m.ref()));
  }
  return copy;
}

// Only the objects of one type of buf, in order.
template <class T>
osmium::memory::Buffer only(const osmium::memory::Buffer& buf) {
  osmium::memory::Buffer out(buf.committed(), osmium::memory::Buffer::auto_grow::yes);
  for (const auto& o : buf.select<T>()) out.add_item(o);
  out.commit();
  return out;
}

// nx x ny copies of src. Concatenated: each copy's nodes, ways and relations in turn (nodes
// follow relations). Sorted by type: every copy's nodes, then every copy's ways, then the
// relations, in id order, as real extracts (Geofabrik, the planet) are written.
void write_tiled(const fs::path& src, const fs::path& dst, int nx, int ny, bool sorted = false) {
  const osmium::memory::Buffer all = osmium::io::read_file(src.string());
  double min_lon = 1e9, max_lon = -1e9, min_lat = 1e9, max_lat = -1e9;
  for (const auto& n : all.select<osmium::Node>()) {
    if (!n.location().valid()) continue;
    min_lon = std::min(min_lon, n.location().lon()), max_lon = std::max(max_lon, n.location().lon());
    min_lat = std::min(min_lat, n.location().lat()), max_lat = std::max(max_lat, n.location().lat());
  }
  const double dlon = max_lon - min_lon + 0.003, dlat = max_lat - min_lat + 0.002;
  osmium::io::Header header;
  header.set("generator", "dgkit bench_raster");
  osmium::io::Writer writer(dst.string(), header, osmium::io::overwrite::allow);
  for (int type = 0; type < (sorted ? 3 : 1); ++type)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        osmium::memory::Buffer copy = shifted_copy(all, j * nx + i, i * dlon, j * dlat);
        if (!sorted)
          writer(std::move(copy));
        else if (type == 0)
          writer(only<osmium::Node>(copy));
        else if (type == 1)
          writer(only<osmium::Way>(copy));
        else
          writer(only<osmium::Relation>(copy));
      }
  writer.close();
}

struct Row {
  std::string map;
  int copies = 0;
  double mb = 0;
  nlohmann::json old_case, new_case, cached_case, region_case, region_cached_case;
};

nlohmann::json run_case(const char* self, const fs::path& map, const char* mode, int crops, int repeat,
                        std::size_t first_edges, double tile_m = SceneOptions{}.tile_m) {
  const std::string cmd = std::string(self) + " --map-size-case " + map.string() + " " + mode + " " +
                          std::to_string(crops) + " " + std::to_string(repeat) + " " + std::to_string(first_edges) +
                          " " + std::to_string(tile_m);
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return nullptr;
  std::string out;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  if (::pclose(p) != 0) return nullptr;
  const auto j = nlohmann::json::parse(out, nullptr, false);
  return j.is_discarded() ? nlohmann::json(nullptr) : j;
}

double num(const nlohmann::json& j, const char* k) { return j.is_object() ? j.value(k, 0.0) : 0.0; }

void print_row(const Row& r, const Row& base) {
  const auto pick = [](const Row& x, const std::string& mode) -> const nlohmann::json& {
    return mode == "old"         ? x.old_case
           : mode == "new"       ? x.new_case
           : mode == "new+cache" ? x.cached_case
           : mode == "region"    ? x.region_case
                                 : x.region_cached_case;
  };
  for (const std::string mode : {"old", "new", "new+cache", "region", "region+cache"}) {
    const auto& c = pick(r, mode);
    const auto& b = pick(base, mode);
    if (!c.is_object()) {
      std::printf("   %-7s %4dx %5.1f MB  %-12s (not run)\n", r.map.c_str(), r.copies, r.mb, mode.c_str());
      continue;
    }
    const double setup = num(c, "read_s") + num(c, "scene_s") + num(c, "first_crop_s");
    const double bsetup = num(b, "read_s") + num(b, "scene_s") + num(b, "first_crop_s");
    std::printf(
        "   %-7s %4dx %5.1f MB  %-12s read %6.3f s  surface %6.2f s  1st crop %6.3f s  = %6.2f s (%5.2fx)"
        "  mem %7.1f MB (%5.2fx; graph %6.1f)  %.3f ms/crop (%4.2fx)  tiles %g/%g\n",
        r.map.c_str(), r.copies, r.mb, mode.c_str(), num(c, "read_s"), num(c, "scene_s"), num(c, "first_crop_s"), setup,
        setup / bsetup, num(c, "mem_mb"), num(c, "mem_mb") / num(b, "mem_mb"), num(c, "graph_mb"),
        num(c, "ms_per_crop"), num(c, "ms_per_crop") / num(b, "ms_per_crop"), num(c, "tiles_built"), num(c, "tiles"));
  }
}

void print_ratios(const nlohmann::json& o, const nlohmann::json& c, const char* what) {
  if (!o.is_object() || !c.is_object()) return;
  const double so = num(o, "read_s") + num(o, "scene_s") + num(o, "first_crop_s");
  const double sc = num(c, "read_s") + num(c, "scene_s") + num(c, "first_crop_s");
  std::printf(
      "   %s, 100x vs Oxford: setup %.2fx (without reading the map %.2fx), memory %.2fx (without the graph "
      "%.2fx) (targets <= 2x); ms per crop %.2fx (target <= 1.3x); graph route setup (one goal) %.1f vs %.1f ms\n",
      what, sc / so, (num(c, "scene_s") + num(c, "first_crop_s")) / (num(o, "scene_s") + num(o, "first_crop_s")),
      num(c, "mem_mb") / num(o, "mem_mb"),
      (num(c, "mem_mb") - num(c, "graph_mb")) / (num(o, "mem_mb") - num(o, "graph_mb")),
      num(c, "ms_per_crop") / num(o, "ms_per_crop"), 1e3 * num(c, "router_s"), 1e3 * num(o, "router_s"));
}

}  // namespace

int map_size_case(int argc, char** argv) {
  if (argc < 7) return 2;
  const fs::path map = argv[2];
  const std::string mode = argv[3];
  const bool old = mode == "old";
  const int crops = std::atoi(argv[4]), repeat = std::atoi(argv[5]);
  const auto first_edges = static_cast<std::size_t>(std::atoll(argv[6]));
  set_denormal_flags_for_this_thread();
  const double rss0 = rss_mb();
  auto t0 = Clock::now();
  const LocalFrame frame(FrameKind::kEnuWgs84, {51.7598, -1.2617, 60.0});
  MapCacheReport cache;
  // region, region-cached: only the ways the crops can reach (MapOptions::region, as dgraster
  // crop and batch read maps): the box of the poses (within 400 m of the origin) grown as
  // map_region grows it for routes of the default length.
  MapOptions mo;
  if (mode == "region" || mode == "region-cached") {
    const double m = 3.0 * crop_reach(CropOptions{}) + RouteOptions{}.match_m + 100.0;
    mo.region = MapRegion{-400.0 - m, -400.0 - m, 400.0 + m, 400.0 + m};
  }
  const bool cached = mode == "cached" || mode == "region-cached";
  const RoadGraph g =
      cached ? read_map_cached(map, frame, mo, default_map_cache(map), cache) : read_map(map, frame, mo);
  const double read_s = seconds_since(t0), graph_mb = rss_mb() - rss0;
  // Poses on edges of the first copy near its centre, the same in every map and mode (the
  // edges near the centre come in the same order in a whole graph and a region's).
  std::vector<std::uint32_t> near_edges;
  const auto near = [](Vec2 p) { return std::hypot(p.x, p.y) < 400.0; };
  for (std::size_t i = 0; i < g.edges.size() && i < first_edges; ++i)
    if (near(g.nodes[g.edges[i].from]) && near(g.nodes[g.edges[i].to])) near_edges.push_back(std::uint32_t(i));
  if (near_edges.empty()) return 1;
  std::mt19937 rng(42);
  std::vector<Pose2> poses;
  while (static_cast<int>(poses.size()) < crops) {
    const Edge& e = g.edges[near_edges[std::uniform_int_distribution<std::size_t>(0, near_edges.size() - 1)(rng)]];
    const Vec2 a = g.nodes[e.from], b = g.nodes[e.to];
    const double t = std::uniform_real_distribution<double>(0, 1)(rng);
    poses.push_back({a.x + t * (b.x - a.x), a.y + t * (b.y - a.y), std::atan2(b.y - a.y, b.x - a.x)});
  }
  t0 = Clock::now();
  SceneOptions so;
  if (argc > 7) so.tile_m = std::atof(argv[7]);
  const auto scene = old ? std::make_unique<Scene>(build_road_surface(g)) : std::make_unique<Scene>(g, so);
  const double scene_s = seconds_since(t0);
  Rasterizer r(*scene, CropOptions{});
  CropImage img;
  t0 = Clock::now();
  r.render(poses[0], {}, img);
  const double first_crop_s = seconds_since(t0), mem_mb = rss_mb() - rss0;
  const auto tiles_one = scene->stats();
  t0 = Clock::now();
  for (const auto& p : poses) r.render(p, {}, img);
  const double first_pass_ms = 1e3 * seconds_since(t0) / crops, mem_pass_mb = rss_mb() - rss0;
  double best = 1e300;
  for (int k = 0; k < repeat; ++k) {
    t0 = Clock::now();
    for (const auto& p : poses) r.render(p, {}, img);
    best = std::min(best, 1e3 * seconds_since(t0) / crops);
  }
  // Route setup on this map: one goal's Dijkstra (what FrameRouter does per sequence).
  t0 = Clock::now();
  Router router(g);
  router.set_goal({poses[0].x, poses[0].y}, -100.0, 20.0);
  const double router_s = seconds_since(t0);
  const nlohmann::json j = {{"read_s", read_s},
                            {"graph_mb", graph_mb},
                            {"scene_s", scene_s},
                            {"first_crop_s", first_crop_s},
                            {"mem_mb", mem_mb},
                            {"peak_mb", peak_rss_mb() - rss0},
                            {"ms_per_crop", best},
                            {"first_pass_ms_per_crop", first_pass_ms},
                            {"mem_pass_mb", mem_pass_mb},
                            {"router_s", router_s},
                            {"tiles", tiles_one.tiles},
                            {"tiles_built", tiles_one.tiles_built},
                            {"tiles_built_all", scene->stats().tiles_built},
                            {"nodes", g.nodes.size()},
                            {"ways", g.ways.size()},
                            {"cache_hit", cache.hit}};
  std::printf("%s\n", j.dump().c_str());
  return 0;
}

int map_size_series(const char* self, int crops, int repeat, bool old_at_largest, const char* keep_dir) {
  const fs::path src = std::string(DGKIT_SAMPLES_DIR) + "/osm/oxford.osm.bz2";
  const fs::path dir =
      keep_dir ? fs::path(keep_dir) : fs::temp_directory_path() / ("dgkit-bench-maps-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::vector<Row> rows = {{"oxford", 1, 0, {}, {}, {}, {}, {}},
                           {"tiled", 10, 0, {}, {}, {}, {}, {}},
                           {"country", 100, 0, {}, {}, {}, {}, {}},
                           {"sorted", 100, 0, {}, {}, {}, {}, {}}};  // the same, sorted by type
  const int nx[] = {1, 5, 10, 10}, ny[] = {1, 2, 10, 10};
  const std::size_t first_edges =
      read_map(src, LocalFrame(FrameKind::kEnuWgs84, {51.7598, -1.2617, 60.0})).edges.size();
  std::printf(
      "5. map size (tiled copies of samples/osm/oxford.osm.bz2 as PBF, fresh process each; setup = read + "
      "surface + first crop; mem = RSS after the first crop minus RSS before reading; ms/crop: %d crops near "
      "the first copy's centre, best of %d, after a first pass):\n",
      crops, repeat);
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const bool sorted = rows[k].map == "sorted";
    const fs::path f = dir / ("oxford-" + std::to_string(rows[k].copies) + (sorted ? "x-sorted" : "x") + ".osm.pbf");
    write_tiled(src, f, nx[k], ny[k], sorted);
    rows[k].mb = static_cast<double>(fs::file_size(f)) / (1024.0 * 1024.0);
    if (rows[k].copies < 100 || (old_at_largest && !sorted))
      rows[k].old_case = run_case(self, f, "old", crops, repeat, first_edges);
    rows[k].new_case = run_case(self, f, "new", crops, repeat, first_edges);
    (void)run_case(self, f, "cached", 1, 1, first_edges);  // writes the cache file
    rows[k].cached_case = run_case(self, f, "cached", crops, repeat, first_edges);
    rows[k].region_case = run_case(self, f, "region", crops, repeat, first_edges);
    rows[k].region_cached_case = run_case(self, f, "region-cached", crops, repeat, first_edges);
    print_row(rows[k], rows[0]);
    std::fflush(stdout);
  }
  // The tile size: the first crop's setup against the cost of a drive (the first pass builds
  // the tiles its 400 m disc of poses reaches) and a warm crop, on the largest map.
  const fs::path largest = dir / "oxford-100x.osm.pbf";
  std::printf(
      "   tile size on the 100x map: side, first crop (s), first pass (ms per crop), warm (ms per crop), "
      "memory after the first pass (MB), tiles built\n");
  for (const double t : {64.0, 128.0, 256.0, 512.0, 1024.0}) {
    const auto j = run_case(self, largest, "new", crops, repeat, first_edges, t);
    std::printf("   %6.0f m  %6.3f  %6.3f  %6.3f  %6.1f  %g\n", t, num(j, "first_crop_s"),
                num(j, "first_pass_ms_per_crop"), num(j, "ms_per_crop"), num(j, "mem_pass_mb"),
                num(j, "tiles_built_all"));
  }
  const Row& country = rows[2];
  print_ratios(rows[0].new_case, country.new_case, "lazy tiles (first run)");
  print_ratios(rows[0].cached_case, country.cached_case, "lazy tiles + graph cache (second run)");
  print_ratios(rows[0].region_case, country.region_case, "lazy tiles + map region (first run)");
  print_ratios(rows[0].region_cached_case, country.region_cached_case,
               "lazy tiles + map region + graph cache (second run; dgraster crop and batch)");
  print_ratios(rows[0].region_case, rows[3].region_case, "sorted by type, lazy tiles + map region (first run)");
  if (!keep_dir) fs::remove_all(dir);
  for (const auto& r : rows)
    if (!r.new_case.is_object()) return 1;
  return 0;
}

}  // namespace dgkit::bench
