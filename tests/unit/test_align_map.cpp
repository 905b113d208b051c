// dgkit::align_map (ICP of tracks onto roads) and core's pose sets, on a synthetic road grid
// whose distances are known in closed form.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>

#include "dgkit/align/map.hpp"
#include "dgkit/core/checksum.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/core/pose.hpp"
#include "dgkit/map/graph.hpp"
#include "synthetic.hpp"

namespace dgkit::align {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = std::numbers::pi;
constexpr double kGrid = 100.0;  // block size (m)
constexpr int kLines = 7;        // roads x = 0, 100, ..., 600 and the same in y

// A grid of two-way residential roads, width 6 m, nodes every 100 m.
map::RoadGraph grid() {
  map::RoadGraph g;
  std::vector<std::uint32_t> id(kLines * kLines);
  for (int i = 0; i < kLines; ++i)
    for (int j = 0; j < kLines; ++j) id[i * kLines + j] = g.add_node({i * kGrid, j * kGrid});
  for (int i = 0; i < kLines; ++i) {
    map::Way h, v;
    h.cls = v.cls = map::RoadClass::kResidential;
    h.width_m = v.width_m = 6.0;
    for (int j = 0; j < kLines; ++j) {
      h.nodes.push_back(id[j * kLines + i]);  // along x at y = i * 100
      v.nodes.push_back(id[i * kLines + j]);  // along y at x = i * 100
    }
    g.add_way(h);
    g.add_way(v);
  }
  g.finalize();
  return g;
}

// Distance to the nearest grid road, in closed form (independent of the map code).
double grid_distance(const Eigen::Vector3d& p) {
  const auto to_line = [](double c) {
    const double k = std::clamp(std::round(c / kGrid), 0.0, kLines - 1.0);
    return std::abs(c - k * kGrid);
  };
  const auto clamp_out = [](double c) { return std::max({0.0, -c, c - (kLines - 1) * kGrid}); };
  // Nearest of: a vertical road (x = const), or a horizontal one (y = const).
  const double dv = std::hypot(to_line(p.x()), clamp_out(p.y()));
  const double dh = std::hypot(to_line(p.y()), clamp_out(p.x()));
  return std::min(dv, dh);
}

// Poses 1 m apart (10 m/s, 10 Hz) driving along the grid through the corners given.
Sequence drive(const std::vector<Eigen::Vector2d>& corners, const std::string& name = "drive") {
  Sequence s;
  s.info.name = name;
  s.info.env = "synthetic";
  s.info.source = "test";
  std::int64_t i = 0;
  for (std::size_t k = 0; k + 1 < corners.size(); ++k) {
    const Eigen::Vector2d a = corners[k], b = corners[k + 1];
    const double len = (b - a).norm();
    const Eigen::Vector2d d = (b - a) / len;
    for (double t = 0; t < len; t += 1.0) {
      Frame f;
      f.index = i;
      f.t_ns = 1'000'000'000 + i * 100'000'000;
      const Eigen::Vector2d p = a + t * d;
      f.p = {p.x(), p.y(), 0.5};
      f.yaw = std::atan2(d.y(), d.x());
      f.v = {10 * d.x(), 10 * d.y(), 0};
      f.speed = 10;
      f.image = "images/" + name + "/" + std::to_string(i) + ".png";
      s.frames.push_back(f);
      ++i;
    }
  }
  s.info.frames = i;
  return s;
}

const std::vector<Eigen::Vector2d> kRoute = {{0, 0},     {300, 0},   {300, 200}, {100, 200},
                                             {100, 500}, {500, 500}, {500, 300}};

// Moves every pose: rotation by deg about pivot, then offset(s) with s the path length.
void perturb(Sequence& s, double deg, Eigen::Vector2d pivot, const std::function<Eigen::Vector2d(double)>& offset) {
  const Eigen::Rotation2Dd r(deg * kPi / 180);
  double path = 0;
  Eigen::Vector2d prev = s.frames.front().p.head<2>();
  for (auto& f : s.frames) {
    path += (f.p.head<2>() - prev).norm();
    prev = f.p.head<2>();
    const Eigen::Vector2d q = r * (f.p.head<2>() - pivot) + pivot + offset(path);
    f.p.head<2>() = q;
    f.yaw = wrap_angle(f.yaw + deg * kPi / 180);
    f.v.head<2>() = r * f.v.head<2>();
  }
}

std::vector<Eigen::Vector3d> positions(const Sequence& s) {
  std::vector<Eigen::Vector3d> p;
  for (const auto& f : s.frames) p.push_back(f.p);
  return p;
}
std::vector<double> yaws(const Sequence& s) {
  std::vector<double> y;
  for (const auto& f : s.frames) y.push_back(f.yaw);
  return y;
}
double mean_grid_distance(const std::vector<Eigen::Vector3d>& p) {
  double sum = 0;
  for (const auto& q : p) sum += grid_distance(q);
  return sum / static_cast<double>(p.size());
}

TrackFit fit(const map::RoadGraph& g, const Sequence& s, const MapAlignOptions& o) {
  const auto p = positions(s);
  Eigen::Vector2d lo, hi;
  map_box(p, o, lo, hi);
  const MapTarget target(g, o, lo, hi);
  return fit_track(target, p, yaws(s), o);
}

TEST(AlignMap, DistanceIsExactOnTheGrid) {
  const auto g = grid();
  MapAlignOptions o;
  const MapTarget t(g, o, {-300, -300}, {900, 900});
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(3, 40, 0), Eigen::Vector3d(150, 131.25, 0),
                                   Eigen::Vector3d(-7, -9, 0), Eigen::Vector3d(601.5, 333, 0)})
    EXPECT_NEAR(t.distance(p.head<2>()), grid_distance(p), 1e-4) << p.transpose();
  const std::vector<Eigen::Vector3d> ps = {{0, 10, 0}, {1, 20, 0}, {2, 30, 0}, {4, 40, 0}};
  const DistanceStats s = t.stats(ps);
  EXPECT_NEAR(s.mean, 7.0 / 4, 1e-6);
  EXPECT_NEAR(s.median, 1.0, 1e-6);  // nearest rank
  EXPECT_NEAR(s.p95, 4.0, 1e-6);
  EXPECT_NEAR(s.max, 4.0, 1e-6);
}

TEST(AlignMap, OffsetAndRotatedTrackPulledBack2d) {
  const auto g = grid();
  const Sequence truth = drive(kRoute);
  Sequence s = truth;
  perturb(s, 2.0, {250, 250}, [](double) { return Eigen::Vector2d(2.4, -1.8); });  // 3 m
  ASSERT_GT(mean_grid_distance(positions(s)), 2.0);
  const TrackFit f = fit(g, s, {});
  ASSERT_TRUE(f.refusal.empty()) << f.refusal;
  EXPECT_LT(mean_grid_distance(f.positions), 0.2);
  EXPECT_NEAR(f.after.mean, mean_grid_distance(f.positions), 1e-3);
  EXPECT_NEAR(f.before.mean, mean_grid_distance(positions(s)), 1e-3);
  EXPECT_GT(f.before.p95, f.after.p95);
  // The transform undoes the perturbation: poses back where they were, heading by -2 deg.
  double err = 0;
  for (std::size_t i = 0; i < truth.frames.size(); ++i) err += (f.positions[i] - truth.frames[i].p).norm();
  EXPECT_LT(err / static_cast<double>(truth.frames.size()), 0.2);
  const double yaw = std::atan2(f.sequence.transform.rotation(1, 0), f.sequence.transform.rotation(0, 0));
  EXPECT_NEAR(yaw * 180 / kPi, -2.0, 0.05);
  EXPECT_DOUBLE_EQ(f.positions[10].z(), 0.5);                                // 2d leaves z alone
  EXPECT_NEAR(f.max_shift_m, 3.0 + 2 * std::sin(1 * kPi / 180) * 354, 1.0);  // farthest pose ~354 m from the pivot
}

TEST(AlignMap, ThreeDimensionalModeLevelsOntoThePlane) {
  const auto g = grid();
  const Sequence truth = drive(kRoute);
  Sequence s = truth;
  perturb(s, 2.0, {250, 250}, [](double) { return Eigen::Vector2d(2.4, -1.8); });
  MapAlignOptions o;
  o.mode = MapMode::k3d;
  const TrackFit f = fit(g, s, o);
  ASSERT_TRUE(f.refusal.empty()) << f.refusal;
  EXPECT_LT(mean_grid_distance(f.positions), 0.2);
  EXPECT_NEAR(f.positions[10].z(), 0.0, 0.05);  // z = 0.5 brought onto the map plane
}

TEST(AlignMap, WindowsFollowASlowlyVaryingOffset) {
  const auto g = grid();
  Sequence s = drive(kRoute);
  const double total = static_cast<double>(s.frames.size());
  perturb(s, 0.0, {0, 0}, [&](double path) {
    const double u = path / total;
    return Eigen::Vector2d(1.5 + 2 * std::cos(2 * kPi * u), 2 * std::sin(2 * kPi * u));  // drifts around
  });
  const TrackFit whole = fit(g, s, {});
  MapAlignOptions o;
  o.window_m = 200;
  const TrackFit win = fit(g, s, o);
  ASSERT_TRUE(whole.refusal.empty()) << whole.refusal;
  ASSERT_TRUE(win.refusal.empty()) << win.refusal;
  EXPECT_GE(win.windows.size(), 6u);
  const double m_whole = mean_grid_distance(whole.positions), m_win = mean_grid_distance(win.positions);
  EXPECT_GT(m_whole, 0.8);  // one rigid transform cannot follow the drift
  EXPECT_LT(m_win, 0.35);
  // Continuous: neighbouring corrected poses stay about 1 m apart.
  for (std::size_t i = 1; i < win.positions.size(); ++i)
    EXPECT_LT((win.positions[i] - win.positions[i - 1]).norm(), 1.3) << i;
}

TEST(AlignMap, LaneCentresByDrivingSide) {
  const auto g = grid();
  Sequence truth = drive(kRoute);
  // Drive in the right-hand lane: 1.5 m (width / 4) to the right of the direction of travel.
  for (auto& f : truth.frames) {
    const Eigen::Vector2d right(std::sin(f.yaw), -std::cos(f.yaw));
    f.p.head<2>() += 1.5 * right;
  }
  Sequence s = truth;
  perturb(s, 1.0, {250, 250}, [](double) { return Eigen::Vector2d(-2.0, 1.0); });
  MapAlignOptions o;
  o.lanes = LaneMode::kRight;
  const TrackFit f = fit(g, s, o);
  ASSERT_TRUE(f.refusal.empty()) << f.refusal;
  EXPECT_LT(f.after.mean, 0.2);  // distance to the lane-centre lines
  double err = 0;
  for (std::size_t i = 0; i < truth.frames.size(); ++i) err += (f.positions[i] - truth.frames[i].p).norm();
  EXPECT_LT(err / static_cast<double>(truth.frames.size()), 0.25);
}

TEST(AlignMap, RefusesFarOffTrack) {
  const auto g = grid();
  Sequence s = drive(kRoute);
  perturb(s, 0.0, {0, 0}, [](double) { return Eigen::Vector2d(50, 50); });  // block centres
  const TrackFit f = fit(g, s, {});
  EXPECT_NE(f.refusal.find("not converged"), std::string::npos) << f.refusal;
}

TEST(AlignMap, RefusesBeyondLimits) {
  const auto g = grid();
  Sequence s = drive(kRoute);
  perturb(s, 2.0, {250, 250}, [](double) { return Eigen::Vector2d(2.4, -1.8); });
  MapAlignOptions o;
  o.max_shift_m = 5;
  const TrackFit f = fit(g, s, o);
  EXPECT_EQ(f.refusal.rfind("beyond limits: the correction moves a pose by", 0), 0u) << f.refusal;
  o = {};
  o.max_rot_deg = 1;
  EXPECT_EQ(fit(g, s, o).refusal.rfind("beyond limits: the correction rotates by", 0), 0u);
}

TEST(AlignMap, AlreadyAlignedTrackGainsNothing) {
  const auto g = grid();
  const TrackFit f = fit(g, drive(kRoute), {});
  EXPECT_TRUE(f.refusal.empty()) << f.refusal;
  EXPECT_TRUE(f.gain_below_min);
  EXPECT_LT(f.before.mean, 1e-9);
  EXPECT_LT(f.max_shift_m, 0.05);
}

TEST(AlignMap, NoRoadNearThePoses) {
  const auto g = grid();
  MapAlignOptions o;
  EXPECT_THROW(MapTarget(g, o, {5000, 5000}, {6000, 6000}), DataError);
}

TEST(AlignMap, OptionsNameTheField) {
  MapAlignOptions o;
  EXPECT_EQ(o.check(), "");
  o.max_corr_m = 0;
  EXPECT_EQ(o.check(), "max_corr_m = 0: must be in (0, 1000] m");
  o = {};
  o.window_m = 5;
  EXPECT_EQ(o.check(), "window_m = 5: must be 0 (per sequence) or in [10, 1e6] m");
  o = {};
  o.min_inliers = 1.5;
  EXPECT_EQ(o.check(), "min_inliers = 1.5: must be in [0, 1]");
  MapMode m;
  LaneMode l;
  EXPECT_TRUE(kMapModeNames.parse("3d", m));
  EXPECT_FALSE(kMapModeNames.parse("2D", m));
  EXPECT_TRUE(kLaneModeNames.parse("left", l));
  EXPECT_FALSE(kLaneModeNames.parse("middle", l));
  ASSERT_TRUE(kLaneModeNames.parse("center", l));
  EXPECT_EQ(kLaneModeNames.name(l), "centre");
}

// --- a dataset on the grid, its pose set, and core's pose set reader ---------------------------

fs::path write_dataset(const std::string& tag, std::vector<Sequence> seqs) {
  const fs::path root = test::temp_dir(tag);
  DatasetWriter w(root);
  const std::uint8_t png[] = {1, 2, 3};
  Manifest m;
  m.source_kind = "synthetic";
  m.origin = {51.75, -1.26, 60.0};
  const LocalFrame frame(FrameKind::kEnuWgs84, m.origin);
  for (auto& s : seqs) {
    for (auto& f : s.frames) {
      f.geo = frame.reverse(f.p);
      w.put_file(f.image, png);
    }
    m.sequences.push_back(s.info);
  }
  w.commit(m, seqs);
  return root;
}

TEST(AlignMapDataset, PoseSetRoundTripsAndValidates) {
  const auto g = grid();
  Sequence a = drive(kRoute, "a");
  perturb(a, 2.0, {250, 250}, [](double) { return Eigen::Vector2d(2.4, -1.8); });
  Sequence b = drive({{600, 0}, {600, 400}, {200, 400}, {200, 100}}, "b");
  perturb(b, -1.0, {400, 200}, [](double) { return Eigen::Vector2d(-1.0, 2.0); });
  const fs::path root = write_dataset("posesets", {a, b});
  const std::string manifest_before = read_file(root / kManifestName);
  const std::string frames_before = read_file(root / kFramesName);
  // The manifest of a dataset without pose sets round-trips byte for byte (no "pose_sets" key).
  EXPECT_EQ(manifest_json(parse_manifest(manifest_before, "m")), manifest_before);
  EXPECT_EQ(manifest_before.find("pose_sets"), std::string::npos);

  const Dataset ds = read_dataset(root);
  MapAlignOptions o;
  const MapAlignReport r = align_to_map(ds, g, o);
  ASSERT_EQ(r.status, "aligned") << r.message;
  ASSERT_EQ(r.corrected.size(), 2u);
  for (const auto& seq : r.corrected) EXPECT_LT(mean_grid_distance(positions(seq)), 0.2) << seq.info.name;
  // Attitude and velocity turned with the track; lat/lon follow the corrected position.
  const LocalFrame frame(ds.manifest.frame, ds.manifest.origin);
  const Frame& f0 = r.corrected[0].frames[5];
  EXPECT_NEAR(wrap_angle(f0.yaw - ds.sequences[0].frames[5].yaw) * 180 / kPi, -2.0, 0.05);
  EXPECT_NEAR(std::atan2(f0.v.y(), f0.v.x()), f0.yaw, 1e-9);
  EXPECT_LT((frame.forward(f0.geo) - f0.p).norm(), 1e-6);

  add_pose_set(root, "icp", "dgalign map", map_details_json(r, o, "grid", "0"), r.corrected);
  EXPECT_EQ(read_file(root / kFramesName), frames_before);  // the original poses stay
  const Dataset again = read_dataset(root);                 // validates, pose set included
  ASSERT_EQ(again.manifest.pose_sets.size(), 1u);
  const PoseSetInfo& ps = again.manifest.pose_sets[0];
  EXPECT_EQ(ps.created_by, "dgalign map");
  ASSERT_EQ(ps.sequences.size(), 2u);
  EXPECT_EQ(ps.sequences[1].file, "poses/icp/b.csv");
  EXPECT_EQ(ps.sequences[1].sha256, sha256_file(root / "poses/icp/b.csv"));
  EXPECT_EQ(again.manifest.files.at("poses/icp/b.csv").sha256, ps.sequences[1].sha256);
  const auto details = nlohmann::json::parse(ps.details_json);
  EXPECT_EQ(details["options"]["mode"], "2d");
  EXPECT_EQ(details["sequences"][0]["name"], "a");
  EXPECT_LT(details["sequences"][0]["after"]["mean"].get<double>(), 0.2);
  // Manifest with a pose set round-trips too.
  const std::string manifest_after = read_file(root / kManifestName);
  EXPECT_EQ(manifest_json(parse_manifest(manifest_after, "m")), manifest_after);

  const Dataset applied = apply_pose_set(again, "icp");
  for (std::size_t k = 0; k < 2; ++k)
    for (std::size_t i = 0; i < applied.sequences[k].frames.size(); ++i) {
      const Frame& x = applied.sequences[k].frames[i];
      const Frame& y = r.corrected[k].frames[i];
      ASSERT_EQ(x.p, y.p);  // shortest round-trip formatting: bit-identical
      ASSERT_EQ(x.yaw, y.yaw);
      ASSERT_EQ(x.geo.lat, y.geo.lat);
      ASSERT_EQ(x.image, ds.sequences[k].frames[i].image);
      ASSERT_EQ(x.t_ns, ds.sequences[k].frames[i].t_ns);
    }
  // Sets are never overwritten; unknown sets are named.
  EXPECT_THROW(add_pose_set(root, "icp", "x", "{}", r.corrected), UsageError);
  try {
    (void)read_pose_set(again, "nope");
    FAIL();
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("no pose set 'nope' (the dataset has icp)"), std::string::npos) << e.what();
  }
}

TEST(AlignMapDataset, AlreadyAlignedAndRefusedWriteNothing) {
  const auto g = grid();
  const fs::path root = write_dataset("aligned", {drive(kRoute, "a")});
  const Dataset ds = read_dataset(root);
  EXPECT_EQ(align_to_map(ds, g, {}).status, "already aligned");
  Sequence far = drive(kRoute, "a");
  perturb(far, 0.0, {0, 0}, [](double) { return Eigen::Vector2d(50, 50); });
  const fs::path root2 = write_dataset("far", {far});
  const MapAlignReport r = align_to_map(read_dataset(root2), g, {});
  EXPECT_EQ(r.status, "refused");
  EXPECT_EQ(r.message.rfind("sequence 'a': not converged", 0), 0u) << r.message;
  EXPECT_TRUE(r.corrected.empty());
}

// Rewrites one pose set file and fixes its digests in the manifest, so only the content is wrong.
void tamper(const fs::path& root, const std::string& rel, const std::string& body) {
  write_file_atomic(root / rel, body);
  Manifest m = parse_manifest(read_file(root / kManifestName), "m");
  const std::string sha =
      sha256_hex(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(body.data()), body.size()));
  m.files[rel] = {sha, body.size()};
  for (auto& ps : m.pose_sets)
    for (auto& s : ps.sequences)
      if (s.file == rel) s.sha256 = sha;
  write_file_atomic(root / kManifestName, manifest_json(m));
}

TEST(AlignMapDataset, BadPoseFilesNameFileAndLine) {
  Sequence a = drive({{0, 0}, {0, 30}}, "a");
  const fs::path root = write_dataset("badposes", {a});
  Dataset ds = read_dataset(root);
  add_pose_set(root, "p", "test", "{}", ds.sequences);
  const std::string rel = "poses/p/a.csv";
  const std::string good = read_file(root / rel);
  const std::string file = (root / rel).string();
  const auto expect_error = [&](const std::string& body, const std::string& what) {
    tamper(root, rel, body);
    try {
      (void)read_dataset(root);
      ADD_FAILURE() << "accepted: " << what;
    } catch (const DataError& e) {
      EXPECT_EQ(std::string(e.what()), what);
    }
  };
  const auto line2 = good.find('\n') + 1;
  const auto line3 = good.find('\n', line2) + 1;
  std::string row = good.substr(line2, line3 - line2);
  const auto replace_row = [&](const std::string& r2) { return good.substr(0, line2) + r2 + good.substr(line3); };
  expect_error("index,t_ns,x\n",
               "file '" + file + "' line 1: unexpected header; expected '" + good.substr(0, good.find('\n')) + "'");
  expect_error(replace_row("0,1000000000,1,2\n"), "file '" + file + "' line 2: expected 15 fields, found 4");
  {
    std::string r2 = row;
    r2.replace(0, r2.find(',', 2), "0,1000000001");  // index 0, wrong time
    expect_error(
        replace_row(r2),
        "file '" + file + "' line 2: column 't_ns': 1000000001 differs from frame 0's time 1000000000 in frames.csv");
  }
  {
    std::string r2 = row;
    const auto c = r2.find(',', r2.find(',') + 1);  // after t_ns
    r2.replace(c + 1, r2.find(',', c + 1) - c - 1, "nan");
    expect_error(replace_row(r2), "file '" + file + "' line 2: column 'x': expected a finite number, got 'nan'");
  }
  expect_error(good.substr(0, line3), "file '" + file + "': 1 rows, sequence 'a' has 30 frames");
  // A changed file without fixing the digest: checksum mismatch (also what validate reports).
  tamper(root, rel, good);
  write_file_atomic(root / rel, good.substr(0, good.size() - 2) + "9\n");
  EXPECT_THROW((void)read_dataset(root), DataError);
}

}  // namespace
}  // namespace dgkit::align
