// dgsynth's vehicle and raw writers: the bicycle model's kinematics, the speed profile, lane
// keeping on the chosen side, and generated -> converted (the real readers and pipeline of
// convert/) -> the ground truth recovered (< 1 mm without noise, within the noise bounds with
// it), same seed -> same bytes, resume after an interruption.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

#include "dgkit/convert/carla.hpp"
#include "dgkit/convert/kitti.hpp"
#include "dgkit/convert/pipeline.hpp"
#include "dgkit/convert/robotcar.hpp"
#include "dgkit/core/dataset.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/core/pose.hpp"
#include "dgkit/core/text.hpp"
#include "dgkit/synth/drive.hpp"
#include "dgkit/synth/writers.hpp"
#include "synthetic.hpp"

using namespace dgkit;
using namespace dgkit::synth;
namespace fs = std::filesystem;

namespace {

constexpr GeoPoint kOrigin{51.7520, -1.2577, 60.0};

// A 5 x 5 street grid, 120 m blocks, nodes every 30 m, two-way 8 m residential streets; the
// middle east-west street is one-way eastbound.
map::RoadGraph grid() {
  map::RoadGraph g;
  const int n = 5, sub = 4;
  const double block = 120.0;
  std::vector<std::vector<std::uint32_t>> at(n, std::vector<std::uint32_t>(n));
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) at[i][j] = g.add_node({i * block, j * block}, 1 + i * n + j);
  std::int64_t id = 1000;
  const auto street = [&](bool horizontal, int line, map::Direction dir) {
    map::Way w;
    w.osm_id = id++;
    w.cls = map::RoadClass::kResidential;
    w.width_m = 8.0;
    w.direction = dir;
    for (int k = 0; k < n; ++k) {
      w.nodes.push_back(horizontal ? at[k][line] : at[line][k]);
      if (k + 1 < n)
        for (int s = 1; s < sub; ++s) {
          const double f = (k + static_cast<double>(s) / sub) * block;
          w.nodes.push_back(g.add_node(horizontal ? map::Vec2{f, line * block} : map::Vec2{line * block, f}));
        }
    }
    g.add_way(std::move(w));
  };
  for (int l = 0; l < n; ++l) {
    street(true, l, l == 2 ? map::Direction::kForward : map::Direction::kBoth);
    street(false, l, map::Direction::kBoth);
  }
  g.finalize();
  return g;
}

const map::RoadGraph& the_grid() {
  static const map::RoadGraph g = grid();
  return g;
}

DriveOptions drive_options(std::uint64_t seed, double seconds) {
  DriveOptions o;
  o.seed = seed;
  o.duration_s = seconds;
  return o;
}

synth::CameraModel small_camera() {
  synth::CameraModel c;
  c.width = 64;
  c.height = 48;
  c.fx = c.fy = 40.0;
  c.cx = 31.5;
  c.cy = 23.5;
  return c;
}

LogOptions log_options(RawFormat f, std::int64_t frames, double rate, bool noise, std::uint64_t seed = 7) {
  LogOptions o;
  o.format = f;
  o.frames = frames;
  o.rate_hz = rate;
  o.frame = LocalFrame(FrameKind::kEnuWgs84, kOrigin);
  o.camera = small_camera();
  o.noise.enabled = noise;
  o.seed = seed;
  o.weather = f == RawFormat::kCarla ? "HardRainSunset" : "";
  if (f == RawFormat::kRobotCar)
    o.robotcar_G_vehicle_ins = convert::read_robotcar_extrinsics(convert::robotcar_default_extrinsics() / "ins.txt");
  return o;
}

// A flat image whose colour depends on the slot (the renderer is tested on its own).
cv::Mat flat_image(std::size_t slot) {
  return cv::Mat(48, 64, CV_8UC3, cv::Scalar(static_cast<double>(slot % 200), 90, 30));
}
ImageFn flat_fn() {
  return [](const VehicleState&, std::size_t slot, std::uint64_t* rays) {
    *rays += 64 * 48;
    return flat_image(slot);
  };
}

struct GtRow {
  double x, y, z, yaw, pitch, roll;
};
// Parses ground_truth.csv independently of the writer's data structures.
std::map<std::int64_t, GtRow> read_gt(const fs::path& file) {
  std::map<std::int64_t, GtRow> out;
  text::for_each_line(read_file(file), [&](std::int64_t n, std::string_view line) {
    if (n == 1) {
      EXPECT_EQ(line, "t_ns,x,y,z,yaw,pitch,roll,lat,lon,alt,speed,yaw_rate,steer");
      return;
    }
    const auto f = text::split(line, ',');
    EXPECT_EQ(f.size(), 13u);
    std::int64_t t;
    double v[6];
    EXPECT_TRUE(text::parse_int64(f[0], t));
    for (int i = 0; i < 6; ++i) EXPECT_TRUE(text::parse_double(f[static_cast<std::size_t>(i + 1)], v[i]));
    out[t] = {v[0], v[1], v[2], v[3], v[4], v[5]};
  });
  return out;
}

struct Errors {
  double max_pos = 0, rms_pos = 0, max_rot = 0;
  std::size_t n = 0;
};
// Dataset frames vs the ground truth at the same stamps.
Errors compare(const Dataset& ds, const std::map<std::int64_t, GtRow>& gt) {
  Errors e;
  for (const auto& seq : ds.sequences)
    for (const Frame& f : seq.frames) {
      const auto it = gt.find(f.t_ns);
      if (it == gt.end()) {
        ADD_FAILURE() << "no ground truth at t_ns " << f.t_ns;
        continue;
      }
      const GtRow& r = it->second;
      const double d = (f.p - Eigen::Vector3d(r.x, r.y, r.z)).norm();
      const Eigen::Quaterniond qa = quat_from_rpy(f.roll, f.pitch, f.yaw), qb = quat_from_rpy(r.roll, r.pitch, r.yaw);
      e.max_pos = std::max(e.max_pos, d);
      e.rms_pos += d * d;
      e.max_rot = std::max(e.max_rot, qa.angularDistance(qb));
      ++e.n;
    }
  if (e.n) e.rms_pos = std::sqrt(e.rms_pos / static_cast<double>(e.n));
  return e;
}

Dataset convert_with(std::vector<convert::SourceSequence> seqs, const std::string& kind, const fs::path& out) {
  convert::ConvertOptions co;
  co.origin = kOrigin;
  co.width = 32;
  co.height = 24;
  co.threads = 1;
  convert::convert(std::move(seqs), kind, out, co, "{}");
  return read_dataset(out);
}

fs::path generate_into(const fs::path& dir, const Drive& d, const LogOptions& o,
                       const std::string& recipe = "{\"t\":1}") {
  const GenerateSummary s = generate(d, o, dir, flat_fn(), recipe, false);
  EXPECT_FALSE(s.up_to_date);
  return dir;
}

std::map<std::string, std::string> all_files(const fs::path& root) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file()) out[fs::relative(e.path(), root).string()] = read_file(e.path());
  return out;
}

// --- the vehicle ---------------------------------------------------------------------------

TEST(SynthDrive, BicycleModelKinematics) {
  const Drive d = simulate_drive(the_grid(), drive_options(3, 120.0));
  const double L = VehicleParams{}.wheelbase_m, dt = d.step_s;
  ASSERT_EQ(d.states.size(), 48001u);
  double max_speed = 0;
  for (std::size_t k = 0; k + 1 < d.states.size(); ++k) {
    const VehicleState &a = d.states[k], &b = d.states[k + 1];
    // yaw rate = v tan(steer) / wheelbase, and the yaw advances by it.
    ASSERT_NEAR(a.yaw_rate, a.speed * std::tan(a.steer) / L, 1e-12) << k;
    ASSERT_NEAR(wrap_angle(b.yaw - a.yaw), a.yaw_rate * dt, 1e-12) << k;
    // The rear axle moves along its heading: chord length v dt (arc 2R sin(w dt / 2)), chord
    // direction the mean heading.
    const double chord = std::hypot(b.x - a.x, b.y - a.y);
    const double w = a.yaw_rate;
    ASSERT_NEAR(chord, std::abs(w) > 1e-9 ? 2.0 * a.speed * std::abs(std::sin(0.5 * w * dt) / w) : a.speed * dt, 1e-9)
        << k;
    if (chord > 1e-4) {
      ASSERT_NEAR(wrap_angle(std::atan2(b.y - a.y, b.x - a.x) - a.yaw - 0.5 * a.yaw_rate * dt), 0.0, 1e-7);
    }
    ASSERT_NEAR(b.speed, a.speed + a.accel * dt, 1e-12);
    ASSERT_LE(std::abs(a.steer), VehicleParams{}.max_steer_rad + 1e-12);
    ASSERT_GE(a.speed, 0.0);
    max_speed = std::max(max_speed, a.speed);
  }
  EXPECT_LE(max_speed, VehicleParams{}.cruise_speed + 0.05);
  EXPECT_GT(max_speed, 0.8 * VehicleParams{}.cruise_speed);
}

TEST(SynthDrive, SlowerInTurnsAndStops) {
  const Drive d = simulate_drive(the_grid(), drive_options(5, 300.0));
  double turn = 0, straight = 0, max_lat = 0;
  int nt = 0, ns = 0;
  std::size_t stopped_steps = 0;
  for (const auto& s : d.states) {
    if (s.t < 5) continue;
    if (std::abs(s.yaw_rate) > 0.2)
      turn += s.speed, ++nt;
    else if (std::abs(s.yaw_rate) < 0.01 && s.speed > 1.0)
      straight += s.speed, ++ns;
    max_lat = std::max(max_lat, std::abs(s.speed * s.yaw_rate));
    if (s.speed < 0.01) ++stopped_steps;
  }
  ASSERT_GT(nt, 100);
  ASSERT_GT(ns, 1000);
  EXPECT_LT(turn / nt, 0.7 * straight / ns) << "mean speed in turns vs on straights";
  EXPECT_LT(max_lat, VehicleParams{}.max_lateral_accel * 1.5) << "lateral acceleration";
  // Stops at junctions are held for stop_duration_s (2 s = 800 steps each).
  EXPECT_GE(d.stops, 2);
  EXPECT_GT(stopped_steps, 800u);
}

// Signed offset of the vehicle from the centre line of the matched street (+ = left of travel).
double mean_lane_offset(const Drive& d) {
  const auto& g = the_grid();
  double sum = 0;
  int n = 0;
  for (const auto& s : d.states) {
    if (s.speed < 3 || std::abs(s.yaw_rate) > 0.01) continue;
    const auto m = g.match({s.x, s.y}, s.yaw, 6.0, 0.3);
    if (!m) continue;
    const auto& e = g.edges[m->edge];
    if (g.ways[e.way].direction != map::Direction::kBoth) continue;
    const auto a = g.nodes[e.from], b = g.nodes[e.to];
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    sum += ((b.x - a.x) * (s.y - a.y) - (b.y - a.y) * (s.x - a.x)) / len;
    ++n;
  }
  EXPECT_GT(n, 1000);
  return sum / n;
}

TEST(SynthDrive, KeepsToItsLane) {
  DriveOptions o = drive_options(11, 200.0);
  const double right = mean_lane_offset(simulate_drive(the_grid(), o));
  o.drive_left = true;
  const double left = mean_lane_offset(simulate_drive(the_grid(), o));
  EXPECT_NEAR(right, -2.0, 0.3);  // a quarter of the 8 m street, right of the centre line
  EXPECT_NEAR(left, 2.0, 0.3);
}

TEST(SynthDrive, DeterministicFromTheSeed) {
  const Drive a = simulate_drive(the_grid(), drive_options(42, 30.0));
  const Drive b = simulate_drive(the_grid(), drive_options(42, 30.0));
  const Drive c = simulate_drive(the_grid(), drive_options(43, 30.0));
  ASSERT_EQ(a.states.size(), b.states.size());
  for (std::size_t k = 0; k < a.states.size(); ++k) {
    ASSERT_EQ(a.states[k].x, b.states[k].x);
    ASSERT_EQ(a.states[k].yaw, b.states[k].yaw);
  }
  double diff = 0;
  for (std::size_t k = 0; k < a.states.size(); ++k)
    diff = std::max(diff, std::hypot(a.states[k].x - c.states[k].x, a.states[k].y - c.states[k].y));
  EXPECT_GT(diff, 1.0);
}

TEST(SynthDrive, RejectsBadOptionsAndGraphs) {
  DriveOptions o = drive_options(1, 10.0);
  o.vehicle.cruise_speed = -1;
  EXPECT_THROW(simulate_drive(the_grid(), o), UsageError);
  map::RoadGraph empty;
  empty.finalize();
  EXPECT_THROW(simulate_drive(empty, drive_options(1, 10.0)), DataError);
  // One 50 m street cannot hold a 100 s drive.
  map::RoadGraph tiny;
  map::Way w;
  w.nodes = {tiny.add_node({0, 0}, 1), tiny.add_node({50, 0}, 2)};
  tiny.add_way(w);
  tiny.finalize();
  try {
    simulate_drive(tiny, drive_options(1, 100.0));
    ADD_FAILURE() << "expected a DataError";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("long enough"), std::string::npos) << e.what();
  }
}

TEST(SynthDrive, AStrandedRandomStartStartsElsewhere) {
  // The grid and, 2 km away, a one-way road of 100 m into a 20 m cul-de-sac, with a node every
  // metre (over a third of the graph's nodes): a random start on it drives one leg and is
  // stranded (nothing farther than 50 m is reachable from the cul-de-sac), so the drive starts
  // elsewhere (before 2026-12-25 it was an error).
  map::RoadGraph g = the_grid();
  map::Way in, sac;
  in.osm_id = 9998, sac.osm_id = 9999;
  in.cls = sac.cls = map::RoadClass::kResidential;
  in.direction = map::Direction::kForward;
  for (int x = 0; x <= 100; ++x) in.nodes.push_back(g.add_node({2000.0 + x, 2000.0}));
  sac.nodes.push_back(in.nodes.back());
  for (int y = 1; y <= 20; ++y) sac.nodes.push_back(g.add_node({2100.0, 2000.0 + y}));
  g.add_way(in);
  g.add_way(sac);
  g.finalize();
  int far_starts = 0;
  for (std::uint64_t seed = 1; seed <= 60; ++seed) {
    DriveOptions o = drive_options(seed, 30.0);
    const Drive d = simulate_drive(g, o);  // no throw
    EXPECT_LT(d.states.front().x, 1000.0) << "a drive of the grid, seed " << seed;
    far_starts += d.states.front().x > 1000.0;
  }
  EXPECT_EQ(far_starts, 0);
  // A given start there is kept, and the error names the route.
  DriveOptions o = drive_options(1, 30.0);
  o.from = map::Vec2{2000, 2000};
  EXPECT_THROW(simulate_drive(g, o), DataError);
}

// --- generated -> converted -> ground truth recovered -------------------------------------

TEST(SynthWriters, KittiRecoveredExactlyWithoutNoise) {
  const fs::path tmp = test::temp_dir("synth-kitti");
  const Drive d = simulate_drive(the_grid(), drive_options(7, 41.0));
  const LogOptions o = log_options(RawFormat::kKitti, 400, 10.0, false);
  generate_into(tmp / "raw", d, o);
  ASSERT_TRUE(fs::exists(tmp / "raw/2011_09_26/2011_09_26_drive_0001_sync/oxts/data/0000000399.txt"));
  const std::string packet = read_file(tmp / "raw/2011_09_26/2011_09_26_drive_0001_sync/oxts/data/0000000000.txt");
  EXPECT_EQ(text::split_ws(packet).size(), 30u);
  EXPECT_EQ(read_file(tmp / "raw/2011_09_26/2011_09_26_drive_0001_sync/oxts/timestamps.txt").substr(0, 30),
            "2011-09-26 11:00:00.000000000\n");
  convert::KittiReader r({});
  const Dataset ds = convert_with({r.read(tmp / "raw/2011_09_26/2011_09_26_drive_0001_sync")}, "kitti", tmp / "ds");
  ASSERT_EQ(ds.sequences.at(0).frames.size(), 400u);
  const Errors e = compare(ds, read_gt(tmp / "raw/ground_truth.csv"));
  EXPECT_EQ(e.n, 400u);
  EXPECT_LT(e.max_pos, 1e-3);
  EXPECT_LT(e.max_rot, 1e-6);
  // The calibration is the rendered camera, scaled by the pipeline to the stored size.
  ASSERT_TRUE(ds.sequences[0].info.camera);
  EXPECT_NEAR(ds.sequences[0].info.camera->fx, 20.0, 1e-9);
  fs::remove_all(tmp);
}

TEST(SynthWriters, KittiWithNoiseWithinItsBounds) {
  const fs::path tmp = test::temp_dir("synth-kitti-noise");
  const Drive d = simulate_drive(the_grid(), drive_options(8, 60.0));
  const LogOptions o = log_options(RawFormat::kKitti, 600, 10.0, true);
  generate_into(tmp / "raw", d, o);
  convert::KittiReader r({});
  const Dataset ds = convert_with({r.read(tmp / "raw/2011_09_26/2011_09_26_drive_0001_sync")}, "kitti", tmp / "ds");
  const Errors e = compare(ds, read_gt(tmp / "raw/ground_truth.csv"));
  const NoiseOptions& n = o.noise;
  // Per axis: white + bias (vertical twice); 5 sigma of the total is the bound.
  const double sigma3 = std::sqrt(1 + 1 + 4) * std::hypot(n.pos_white_m, n.pos_bias_m);
  EXPECT_LT(e.max_pos, 5 * sigma3);
  EXPECT_GT(e.rms_pos, 0.2 * sigma3) << "the noise must be there";
  EXPECT_LT(e.max_rot, 5 * (n.yaw_bias_rad + std::sqrt(3.0) * n.att_white_rad));
  fs::remove_all(tmp);
}

TEST(SynthWriters, RobotCarRecoveredExactlyWithoutNoise) {
  const fs::path tmp = test::temp_dir("synth-robotcar");
  DriveOptions dopt = drive_options(9, 25.0);
  dopt.drive_left = true;
  const Drive d = simulate_drive(the_grid(), dopt);
  const LogOptions o = log_options(RawFormat::kRobotCar, 384, 16.0, false);
  generate_into(tmp / "raw", d, o);
  const fs::path run = tmp / "raw/2014-12-09-13-21-02";
  ASSERT_TRUE(fs::exists(run / "gps/ins.csv"));
  ASSERT_TRUE(fs::exists(run / "stereo/centre/1418131262000000.png"));
  const auto gt = read_gt(tmp / "raw/ground_truth.csv");
  for (auto poses : {convert::RobotCarPoses::kVoIns, convert::RobotCarPoses::kIns, convert::RobotCarPoses::kVo}) {
    convert::RobotCarOptions ro;
    ro.poses = poses;
    convert::RobotCarReader r(ro);
    const fs::path out = tmp / ("ds" + std::to_string(static_cast<int>(poses)));
    const Dataset ds = convert_with({r.read(run)}, "robotcar", out);
    ASSERT_EQ(ds.sequences.at(0).frames.size(), 384u);
    const Errors e = compare(ds, gt);
    EXPECT_LT(e.max_pos, 1e-3) << static_cast<int>(poses);
    // INS attitude is slerped from 50 Hz to the camera stamps: 1e-4 rad; VO poses are at them.
    EXPECT_LT(e.max_rot, poses == convert::RobotCarPoses::kIns ? 1e-4 : 1e-5) << static_cast<int>(poses);
  }
  fs::remove_all(tmp);
}

TEST(SynthWriters, RobotCarWithNoise) {
  const fs::path tmp = test::temp_dir("synth-robotcar-noise");
  const Drive d = simulate_drive(the_grid(), drive_options(10, 40.0));
  const LogOptions o = log_options(RawFormat::kRobotCar, 624, 16.0, true);
  generate_into(tmp / "raw", d, o);
  const auto gt = read_gt(tmp / "raw/ground_truth.csv");
  const NoiseOptions& n = o.noise;
  const double sigma3 = std::sqrt(6.0) * std::hypot(n.pos_white_m, n.pos_bias_m);
  convert::RobotCarOptions ro;
  ro.poses = convert::RobotCarPoses::kIns;
  const Errors ins = compare(
      convert_with({convert::RobotCarReader(ro).read(tmp / "raw/2014-12-09-13-21-02")}, "robotcar", tmp / "ins"), gt);
  // The INS noise, plus its attitude error moved through the 1-2 m INS lever arm.
  EXPECT_LT(ins.max_pos, 5 * sigma3 + 0.01);
  EXPECT_GT(ins.rms_pos, 0.2 * sigma3);
  ro.poses = convert::RobotCarPoses::kVo;
  const Errors vo = compare(
      convert_with({convert::RobotCarReader(ro).read(tmp / "raw/2014-12-09-13-21-02")}, "robotcar", tmp / "vo"), gt);
  // VO drifts: larger than the INS error at the end, bounded by a few percent of the distance.
  double dist = 0;
  for (std::size_t k = 1; k < d.states.size(); ++k)
    dist += std::hypot(d.states[k].x - d.states[k - 1].x, d.states[k].y - d.states[k - 1].y);
  EXPECT_GT(vo.max_pos, 0.05);
  EXPECT_LT(vo.max_pos, 0.05 * dist);
  fs::remove_all(tmp);
}

TEST(SynthWriters, CarlaMeasurementsAndRecorderRecovered) {
  const fs::path tmp = test::temp_dir("synth-carla");
  const Drive d = simulate_drive(the_grid(), drive_options(12, 20.0));
  const LogOptions o = log_options(RawFormat::kCarla, 400, 20.0, true);  // CARLA has no noise
  generate_into(tmp / "raw", d, o);
  const auto gt = read_gt(tmp / "raw/ground_truth.csv");
  convert::CarlaOptions co;
  co.georef = convert::read_xodr_georeference(tmp / "raw/dgsynth.xodr");
  EXPECT_NEAR(co.georef.lat, kOrigin.lat, 1e-12);
  const Dataset m =
      convert_with({convert::CarlaReader(co).read(tmp / "raw/HardRainSunset_route7")}, "carla", tmp / "m");
  ASSERT_EQ(m.sequences.at(0).frames.size(), 400u);
  const auto within = [&](const Dataset& ds) {
    // The map frame is at the georeference (altitude 0); with the dataset origin at the
    // ground truth's origin the dataset frame is the ground-truth frame.
    const Errors e = compare(ds, gt);
    EXPECT_LT(e.max_pos, 1e-3);
    EXPECT_LT(e.max_rot, 1e-5);
  };
  within(m);
  co.image_dir = tmp / "raw/recorder/images";
  const Dataset r =
      convert_with({convert::CarlaReader(co).read(tmp / "raw/recorder/HardRainSunset_route7.log")}, "carla", tmp / "r");
  ASSERT_EQ(r.sequences.at(0).frames.size(), 400u);
  EXPECT_EQ(r.sequences[0].info.env, "dgsynth");  // the recorder's map name
  within(r);
  EXPECT_NE(read_file(tmp / "raw/HardRainSunset_route7/measurements/0000.json").find("\"weather\": \"HardRainSunset\""),
            std::string::npos);
  fs::remove_all(tmp);
}

TEST(SynthWriters, SameSeedSameBytesDifferentSeedDifferent) {
  const fs::path tmp = test::temp_dir("synth-bytes");
  for (RawFormat f : {RawFormat::kKitti, RawFormat::kRobotCar, RawFormat::kCarla}) {
    const std::string tag(to_string(f));
    const double rate = f == RawFormat::kRobotCar ? 16.0 : 10.0;
    const auto make = [&](std::uint64_t seed, const std::string& name) {
      const Drive d = simulate_drive(the_grid(), drive_options(seed, 6.0));
      generate_into(tmp / name, d, log_options(f, 50, rate, true, seed));
      return all_files(tmp / name);
    };
    const auto a = make(21, tag + "a"), b = make(21, tag + "b"), c = make(22, tag + "c");
    EXPECT_EQ(a, b) << tag;
    EXPECT_GT(a.size(), 50u);
    ASSERT_EQ(a.count("ground_truth.csv"), 1u);
    EXPECT_NE(a.at("ground_truth.csv"), c.at("ground_truth.csv")) << tag;
  }
  fs::remove_all(tmp);
}

TEST(SynthWriters, ResumesAfterAnInterruptionAndIsANoOpWhenDone) {
  const fs::path tmp = test::temp_dir("synth-resume");
  const Drive d = simulate_drive(the_grid(), drive_options(5, 4.0));
  const LogOptions o = log_options(RawFormat::kKitti, 30, 10.0, true);
  generate_into(tmp / "whole", d, o);
  int calls = 0;
  const ImageFn dying = [&](const VehicleState& s, std::size_t slot, std::uint64_t* rays) {
    if (++calls > 12) throw std::runtime_error("killed");
    return flat_fn()(s, slot, rays);
  };
  EXPECT_THROW(generate(d, o, tmp / "out", dying, "{\"t\":1}", false), std::runtime_error);
  EXPECT_FALSE(fs::exists(tmp / "out"));
  EXPECT_TRUE(fs::exists(tmp / "out.dgkit-partial"));
  const GenerateSummary s = generate(d, o, tmp / "out", flat_fn(), "{\"t\":1}", false);
  EXPECT_EQ(s.images_reused, 12);
  EXPECT_EQ(s.images_rendered, 18);
  EXPECT_FALSE(fs::exists(tmp / "out.dgkit-partial"));
  EXPECT_EQ(all_files(tmp / "out"), all_files(tmp / "whole"));
  const GenerateSummary again = generate(d, o, tmp / "out", flat_fn(), "{\"t\":1}", false);
  EXPECT_TRUE(again.up_to_date);
  EXPECT_THROW(generate(d, o, tmp / "out", flat_fn(), "{\"t\":2}", false), UsageError);
  fs::create_directories(tmp / "other");
  EXPECT_THROW(generate(d, o, tmp / "other", flat_fn(), "{\"t\":1}", false), UsageError);
  fs::remove_all(tmp);
}

TEST(SynthWriters, RobotCarImagesAreGbrgBayer) {
  cv::Mat bgr(4, 4, CV_8UC3, cv::Scalar(10, 20, 30));  // B G R
  const auto png = encode_image(RawFormat::kRobotCar, bgr);
  const cv::Mat raw = cv::imdecode(png, cv::IMREAD_UNCHANGED);
  ASSERT_EQ(raw.type(), CV_8UC1);
  EXPECT_EQ(raw.at<std::uint8_t>(0, 0), 20);  // G
  EXPECT_EQ(raw.at<std::uint8_t>(0, 1), 10);  // B
  EXPECT_EQ(raw.at<std::uint8_t>(1, 0), 30);  // R
  EXPECT_EQ(raw.at<std::uint8_t>(1, 1), 20);  // G
}

TEST(SynthWriters, RejectsRatesOffTheIntegrationGrid) {
  const Drive d = simulate_drive(the_grid(), drive_options(5, 4.0));
  LogOptions o = log_options(RawFormat::kKitti, 30, 15.0, true);
  try {
    make_raw_log(d, o);
    ADD_FAILURE() << "expected a UsageError";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("rate_hz = 15: 15 Hz does not divide the 400 Hz"), std::string::npos)
        << e.what();
  }
  o.rate_hz = 10;
  o.frames = 100;  // 9.9 s of a 4 s drive
  EXPECT_THROW(make_raw_log(d, o), UsageError);
}

}  // namespace
