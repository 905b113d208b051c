// dgkit::align trajectory half: readers, association, Umeyama fits, APE/RPE statistics.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <random>

#include "dgkit/align/traj.hpp"
#include "dgkit/core/error.hpp"

using namespace dgkit;
using namespace dgkit::align;

namespace {

constexpr double kPi = std::numbers::pi;

// A wavy 3-D drive: 10 Hz, turning and climbing, orientation along the path with some roll.
Trajectory synthetic(std::size_t n, std::int64_t t0_ns = 0) {
  Trajectory tr;
  tr.source = "synthetic";
  for (std::size_t i = 0; i < n; ++i) {
    const double s = 0.1 * static_cast<double>(i);
    Pose p;
    p.t_ns = t0_ns + static_cast<std::int64_t>(i) * 100'000'000;
    p.p = {10.0 * std::cos(0.2 * s) + s, 8.0 * std::sin(0.3 * s), 0.5 * std::sin(0.5 * s) + 0.05 * s};
    p.q = Eigen::AngleAxisd(0.3 * s, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(0.05 * std::sin(s), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(0.1 * std::cos(s), Eigen::Vector3d::UnitX());
    tr.poses.push_back(p);
  }
  return tr;
}

// est = T^-1(ref): the estimate in another frame, so that fit(ref, est) should return T.
std::vector<Pose> transformed(const std::vector<Pose>& ref, const Transform& t) {
  std::vector<Pose> out;
  const Eigen::Matrix3d rinv = t.rotation.transpose();
  for (const Pose& p : ref) {
    Pose q = p;
    q.p = rinv * (p.p - t.translation) / t.scale;
    q.q = Eigen::Quaterniond(rinv) * p.q;
    out.push_back(q);
  }
  return out;
}

Transform make(double yaw, double pitch, double roll, Eigen::Vector3d t, double s) {
  Transform x;
  x.rotation = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  x.translation = t;
  x.scale = s;
  return x;
}

void expect_transform_near(const Transform& got, const Transform& want, double tol) {
  EXPECT_LT((got.rotation - want.rotation).cwiseAbs().maxCoeff(), tol);
  EXPECT_LT((got.translation - want.translation).cwiseAbs().maxCoeff(), tol);
  EXPECT_NEAR(got.scale, want.scale, tol);
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const DataError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST(AlignFit, Se3RecoveredExactly) {
  const auto ref = synthetic(200).poses;
  const Transform want = make(0.7, -0.2, 0.3, {100.0, -50.0, 3.0}, 1.0);
  const auto est = transformed(ref, want);
  const Transform got = fit(ref, est, Dof::kSe3);
  expect_transform_near(got, want, 1e-9);
  std::vector<Pose> aligned;
  for (const auto& p : est) aligned.push_back(got.apply(p));
  const Errors e = ape(ref, aligned);
  EXPECT_LT(e.trans_stats.max, 1e-9);
  EXPECT_LT(e.rot_stats.max, 1e-6);  // degrees; acos-free angle, float noise only
}

TEST(AlignFit, Sim3RecoveredExactlyWithScale) {
  const auto ref = synthetic(150).poses;
  const Transform want = make(-2.5, 0.1, -0.05, {-3.0, 7.0, 0.5}, 0.37);
  const Transform got = fit(ref, transformed(ref, want), Dof::kSim3);
  expect_transform_near(got, want, 1e-9);
  // se3 cannot explain the scale: it leaves a clear residual.
  const Transform se3 = fit(ref, transformed(ref, want), Dof::kSe3);
  EXPECT_DOUBLE_EQ(se3.scale, 1.0);
}

TEST(AlignFit, YawOnlyRecoveredExactlyAndKeepsGravity) {
  const auto ref = synthetic(120).poses;
  const Transform want = make(1.9, 0.0, 0.0, {12.0, -4.0, 2.5}, 1.0);
  const Transform got = fit(ref, transformed(ref, want), Dof::kYaw);
  expect_transform_near(got, want, 1e-9);
  // A tilted estimate: yaw-only never tilts; the z axis stays vertical.
  const Transform tilted = make(0.4, 0.05, 0.0, {1.0, 2.0, 3.0}, 1.0);
  const Transform y = fit(ref, transformed(ref, tilted), Dof::kYaw);
  EXPECT_NEAR((y.rotation * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitZ()).norm(), 0.0, 1e-15);
}

TEST(AlignFit, OriginAndFirstN) {
  const auto ref = synthetic(50).poses;
  const Transform want = make(0.3, 0.2, 0.1, {5.0, 6.0, 7.0}, 1.0);
  auto est = transformed(ref, want);
  expect_transform_near(fit(ref, est, Dof::kOrigin), want, 1e-9);
  // Corrupt the tail: the first 20 pairs still give the exact transform.
  for (std::size_t i = 20; i < est.size(); ++i) est[i].p += Eigen::Vector3d(3.0, -1.0, 0.5);
  expect_transform_near(fit(ref, est, Dof::kSe3, 20), want, 1e-9);
  EXPECT_GT((fit(ref, est, Dof::kSe3).translation - want.translation).norm(), 0.1);
}

TEST(AlignFit, NoisyWithinBounds) {
  const auto ref = synthetic(2000).poses;
  const Transform want = make(0.9, 0.02, -0.03, {40.0, 20.0, -1.0}, 1.3);
  auto est = transformed(ref, want);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.05);  // 5 cm in the estimate's frame
  for (auto& p : est) p.p += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
  {
    const Transform got = fit(ref, est, Dof::kSim3);
    EXPECT_LT(Eigen::AngleAxisd(got.rotation.transpose() * want.rotation).angle(), 1e-3);
    EXPECT_LT((got.translation - want.translation).norm(), 0.05);
    EXPECT_NEAR(got.scale, want.scale, 1e-3);
    std::vector<Pose> aligned;
    for (const auto& p : est) aligned.push_back(got.apply(p));
    // APE rmse ~ sqrt(3) * 0.05 * 1.3 = 0.113 m
    EXPECT_NEAR(ape(ref, aligned).trans_stats.rmse, std::sqrt(3.0) * 0.05 * 1.3, 0.01);
  }
  const Transform yaw_want = make(0.9, 0, 0, {40.0, 20.0, -1.0}, 1.0);
  auto est_yaw = transformed(ref, yaw_want);
  for (auto& p : est_yaw) p.p += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
  const Transform y = fit(ref, est_yaw, Dof::kYaw);
  EXPECT_LT(Eigen::AngleAxisd(y.rotation.transpose() * yaw_want.rotation).angle(), 1e-3);
  EXPECT_LT((y.translation - yaw_want.translation).norm(), 0.02);
}

TEST(AlignFit, TooFewPairsAndDegenerate) {
  const auto ref = synthetic(2).poses;
  EXPECT_NE(error_of([&] { fit(ref, ref, Dof::kSe3); }).find("needs at least 3 associated poses, got 2"),
            std::string::npos);
  std::vector<Pose> same(5);
  EXPECT_NE(error_of([&] { fit(same, same, Dof::kSim3); }).find("do not spread"), std::string::npos);
}

TEST(AlignStats, HandComputed) {
  const Stats s = stats_of({3.0, 1.0, 4.0, 1.0, 5.0, 9.0});
  EXPECT_EQ(s.n, 6u);
  EXPECT_DOUBLE_EQ(s.mean, 23.0 / 6.0);
  EXPECT_DOUBLE_EQ(s.median, 3.5);
  EXPECT_DOUBLE_EQ(s.rmse, std::sqrt(133.0 / 6.0));
  EXPECT_NEAR(s.std, std::sqrt(133.0 / 6.0 - (23.0 / 6.0) * (23.0 / 6.0)), 1e-12);
  EXPECT_DOUBLE_EQ(s.min, 1.0);
  EXPECT_DOUBLE_EQ(s.max, 9.0);
  EXPECT_DOUBLE_EQ(stats_of({2.0, 7.0, 4.0}).median, 4.0);
}

TEST(AlignErrors, ApeAndRpeHandComputed) {
  // Reference: straight line along x, 1 m apart, identity orientation. Estimate: offsets
  // (0, 0, 0), (0, 1, 0), (0, 1, 0), (0, 3, 0) in y and the last pose yawed by 90 degrees.
  std::vector<Pose> ref(4), est(4);
  for (int i = 0; i < 4; ++i) {
    ref[i].p = {double(i), 0.0, 0.0};
    est[i].p = ref[i].p;
  }
  est[1].p.y() = 1.0;
  est[2].p.y() = 1.0;
  est[3].p.y() = 3.0;
  est[3].q = Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitZ());
  const Errors a = ape(ref, est);
  EXPECT_DOUBLE_EQ(a.trans_stats.rmse, std::sqrt(11.0 / 4.0));
  EXPECT_DOUBLE_EQ(a.trans_stats.mean, 5.0 / 4.0);
  EXPECT_DOUBLE_EQ(a.trans_stats.median, 1.0);
  EXPECT_DOUBLE_EQ(a.trans_stats.max, 3.0);
  EXPECT_NEAR(a.rot_stats.max, 90.0, 1e-9);
  EXPECT_NEAR(a.rot_stats.mean, 22.5, 1e-9);
  // RPE over 1 frame: relative translations ref (1,0,0); est (1,1,0), (1,0,0), (1,2,0)
  // -> errors 1, 0, 2; rotation errors 0, 0, 90.
  const Errors r = rpe(ref, est, {});
  ASSERT_EQ(r.trans.size(), 3u);
  EXPECT_NEAR(r.trans[0], 1.0, 1e-12);
  EXPECT_NEAR(r.trans[1], 0.0, 1e-12);
  EXPECT_NEAR(r.trans[2], 2.0, 1e-12);
  EXPECT_NEAR(r.trans_stats.rmse, std::sqrt(5.0 / 3.0), 1e-12);
  EXPECT_NEAR(r.rot_stats.max, 90.0, 1e-9);
  // Delta 2 frames, consecutive segments: only (0, 2) fits; all pairs gives (0,2), (1,3).
  RpeOptions o;
  o.delta = 2;
  EXPECT_EQ(rpe(ref, est, o).trans.size(), 1u);
  EXPECT_NEAR(rpe(ref, est, o).trans[0], 1.0, 1e-12);
  o.all_pairs = true;
  EXPECT_EQ(rpe(ref, est, o).trans.size(), 2u);
}

// The pose pairs of evo_rpe (evo/core/filters.py), worked by hand on the trajectories above.
// Reference path steps: 1, 1, 1 m. Estimate path steps: sqrt 2, 1, sqrt 5 m (cumulative 0,
// 1.414, 2.414, 4.650).
TEST(AlignErrors, RpePairsAreEvos) {
  std::vector<Pose> ref(4), est(4);
  for (int i = 0; i < 4; ++i) ref[i].p = est[i].p = {double(i), 0.0, 0.0};
  est[1].p.y() = 1.0;
  est[2].p.y() = 1.0;
  est[3].p.y() = 3.0;
  using P = std::vector<std::pair<std::size_t, std::size_t>>;
  RpeOptions o;
  o.unit = DeltaUnit::kMetres;
  // Consecutive, the estimate's path (evo's default), 1.5 m: the path since the last kept pose
  // reaches 1.5 at pose 2 (2.414) and again at pose 3 (2.236): one pair, (2, 3), not (0, ...).
  o.delta = 1.5;
  EXPECT_EQ(rpe_pairs(ref, est, o), (P{{2, 3}}));
  // All pairs, tolerance 10 % (0.15 m): from 0 the nearest to 1.5 is pose 1 (1.414, off 0.086);
  // from 1 the nearest is pose 2 (1.0, off 0.5 > 0.15): dropped; from 2 pose 3 (2.236): dropped.
  o.all_pairs = true;
  EXPECT_EQ(rpe_pairs(ref, est, o), (P{{0, 1}}));
  // The reference's path (--pairs-from-reference), consecutive, 1 m: poses 1, 2, 3 are kept.
  o = {};
  o.unit = DeltaUnit::kMetres;
  o.pairs_from_reference = true;
  EXPECT_EQ(rpe_pairs(ref, est, o), (P{{1, 2}, {2, 3}}));
  // ... all pairs at 2 m: (0, 2) and (1, 3) exactly; from 2 only 1 m is left.
  o.delta = 2.0;
  o.all_pairs = true;
  EXPECT_EQ(rpe_pairs(ref, est, o), (P{{0, 2}, {1, 3}}));
  // A looser tolerance keeps the nearest even when far: 2 -> 3 (1 m off a 2 m delta).
  o.rel_delta_tol = 0.5;
  EXPECT_EQ(rpe_pairs(ref, est, o), (P{{0, 2}, {1, 3}, {2, 3}}));
  // Frames: 0, d, 2d, ... consecutive; every i with all pairs.
  o = {};
  o.delta = 1;
  EXPECT_EQ(rpe_pairs(ref, est, o), (P{{0, 1}, {1, 2}, {2, 3}}));
  o.delta = 2;
  EXPECT_EQ(rpe_pairs(ref, est, o), (P{{0, 2}}));
  o.all_pairs = true;
  EXPECT_EQ(rpe_pairs(ref, est, o), (P{{0, 2}, {1, 3}}));
}

TEST(AlignAssociate, OffsetGapsAndDifferentLengths) {
  const Trajectory ref = synthetic(100);  // 0 .. 9.9 s
  Trajectory est;
  // Estimate clock 5 s behind, 5 ms jitter, starts at ref 2.0 s, runs past the ref's end, and
  // misses every 10th pose.
  for (int i = 20; i < 130; ++i) {
    if (i % 10 == 3) continue;
    Pose p;
    p.t_ns = std::int64_t(i) * 100'000'000 - 5'000'000'000 + (i % 2 ? 5'000'000 : -5'000'000);
    est.poses.push_back(p);
  }
  AssociationOptions o;
  o.t_offset_s = 5.0;
  const Association a = associate(ref, est, o);
  // ref indices 20..99 minus 23, 33, ..., 93 (8 of them).
  ASSERT_EQ(a.size(), 80u - 8u);
  EXPECT_EQ(a.ref.front(), 20u);
  EXPECT_EQ(a.ref.back(), 99u);
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(std::llabs(ref.poses[a.ref[k]].t_ns - est.poses[a.est[k]].t_ns - 5'000'000'000), 5'000'000);
    if (k > 0) {
      EXPECT_GT(a.ref[k], a.ref[k - 1]);
    }
  }
  o.t_max_diff_s = 0.004;  // tighter than the jitter
  EXPECT_EQ(associate(ref, est, o).size(), 0u);
  o.t_offset_s = 0.0;
  o.t_max_diff_s = 0.01;
  EXPECT_EQ(associate(ref, est, o).size(), 80u - 8u);  // estimate -3..7.9 s overlaps ref 0..7.9 s
}

TEST(AlignAssociate, OneToOne) {
  Trajectory ref, est;
  for (std::int64_t t : {0, 1'000'000'000}) ref.poses.push_back(Pose{t, {}, {}});
  for (std::int64_t t : {-4'000'000, 2'000'000, 5'000'000}) est.poses.push_back(Pose{t, {}, {}});
  const Association a = associate(ref, est, {});
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a.est[0], 1u);  // the closest of the three claims reference pose 0
}

TEST(AlignEvaluate, EndToEndSim3) {
  const Trajectory ref = synthetic(300);
  Trajectory est;
  est.source = "est";
  est.poses = transformed(ref.poses, make(0.5, 0.0, 0.1, {1, 2, 3}, 2.0));
  for (auto& p : est.poses) p.t_ns += 250'000'000;
  TrajOptions o;
  o.dof = Dof::kSim3;
  o.assoc.t_offset_s = -0.25;
  const TrajReport r = evaluate(ref, est, o);
  EXPECT_EQ(r.pairs, 300u);
  EXPECT_NEAR(r.transform.scale, 2.0, 1e-9);
  EXPECT_LT(r.ape.trans_stats.max, 1e-9);
  EXPECT_LT(r.rpe.trans_stats.max, 1e-9);
  o.assoc.t_offset_s = 100.0;
  EXPECT_NE(error_of([&] { evaluate(ref, est, o); }).find("see t_offset_s"), std::string::npos);
  o.n_align = -1;
  EXPECT_THROW(evaluate(ref, est, o), UsageError);
}

TEST(AlignRead, Tum) {
  const Trajectory t = parse_tum(
      "# timestamp tx ty tz qx qy qz qw\n"
      "1305031102.175304 1.3 0.6 1.6 0.5 0.5 -0.5 -0.501\n"
      "\n"
      "1305031102.211214  1.3 0.6 1.6  0 0 0 1 \r\n",
      "a.tum");
  ASSERT_EQ(t.poses.size(), 2u);
  EXPECT_EQ(t.poses[0].t_ns, 1305031102175304000LL);  // exact, no float rounding
  EXPECT_NEAR(t.poses[0].q.norm(), 1.0, 1e-15);
  EXPECT_NEAR(t.poses[0].q.w(), -0.501 / std::sqrt(0.75 + 0.501 * 0.501), 1e-12);
  EXPECT_DOUBLE_EQ(t.poses[1].p.z(), 1.6);
}

TEST(AlignRead, TumErrorsNameFileAndLine) {
  const auto err = [](const std::string& body) { return error_of([&] { parse_tum(body, "e.tum"); }); };
  EXPECT_EQ(err("# c\n0 0 0 0 0 0 0 1\n1 0 0 0 0 0 1\n"),
            "file 'e.tum' line 3: expected 8 values 't x y z qx qy qz qw' (TUM), got 7");
  EXPECT_EQ(err("0 0 0 abc 0 0 0 1\n"), "file 'e.tum' line 1: z: expected a number, got 'abc'");
  EXPECT_EQ(err("0 0 0 0 0 0 0 1\n1 nan 0 0 0 0 0 1\n"), "file 'e.tum' line 2: x: expected a finite number, got 'nan'");
  EXPECT_EQ(err("0 0 0 0 0 0 0 2\n"),
            "file 'e.tum' line 1: quaternion (qx qy qz qw) has norm 2, expected 1 (within 0.01)");
  EXPECT_EQ(err("0 0 0 0 0 0 0 0\n"),
            "file 'e.tum' line 1: quaternion (qx qy qz qw) has norm 0, expected 1 (within 0.01)");
  EXPECT_EQ(err("1 0 0 0 0 0 0 1\n0.5 0 0 0 0 0 0 1\n"),
            "file 'e.tum' line 2: time 0.5 s is not after the previous pose's 1 s");
  EXPECT_EQ(err("x 0 0 0 0 0 0 1\n"), "file 'e.tum' line 1: timestamp: expected seconds, got 'x'");
  EXPECT_EQ(err("# only a comment\n"), "file 'e.tum': no poses");
}

TEST(AlignRead, KittiWithSecondsAndDatetimes) {
  const std::string poses =
      "1 0 0 0 0 1 0 0 0 0 1 0\n"
      "0 -1 0 1.5 1 0 0 2 0 0 1 -0.5\n";
  const Trajectory a = parse_kitti(poses, "p.txt", "0.000000e+00\n1.036e-01\n", "times.txt");
  ASSERT_EQ(a.poses.size(), 2u);
  EXPECT_EQ(a.poses[1].t_ns, 103'600'000);
  EXPECT_EQ(a.poses[1].p, Eigen::Vector3d(1.5, 2, -0.5));
  EXPECT_NEAR(a.poses[1].q.angularDistance(Eigen::Quaterniond(Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitZ()))),
              0.0, 1e-12);
  const Trajectory b =
      parse_kitti(poses, "p.txt", "2011-09-26 13:02:25.964389445\n2011-09-26 13:02:26.064389445\n", "ts.txt");
  EXPECT_EQ(b.poses[1].t_ns - b.poses[0].t_ns, 100'000'000);
}

TEST(AlignRead, KittiErrorsNameFileAndLine) {
  const std::string one = "1 0 0 0 0 1 0 0 0 0 1 0\n";
  const auto err = [](const std::string& p, const std::string& t) {
    return error_of([&] { parse_kitti(p, "p.txt", t, "t.txt"); });
  };
  EXPECT_EQ(err(one + "1 0 0 0 0 1 0 0 0 0 1\n", "0\n1\n"),
            "file 'p.txt' line 2: expected 12 values (3x4 row-major [R | t], KITTI), got 11");
  EXPECT_EQ(err("1 0 0 0 0 1 0 inf 0 0 1 0\n", "0\n"),
            "file 'p.txt' line 1: value 8: expected a finite number, got 'inf'");
  EXPECT_EQ(err("2 0 0 0 0 1 0 0 0 0 1 0\n", "0\n"),
            "file 'p.txt' line 1: the 3x3 block is not a rotation (|R^T R - I| max 3, det 2)");
  EXPECT_EQ(err(one + one, "0\n"), "file 't.txt': has 1 timestamps, fewer than the poses in 'p.txt'");
  EXPECT_EQ(err(one, "0\n1\n"), "file 't.txt': has 2 timestamps but 'p.txt' has 1 poses");
  EXPECT_EQ(err(one, "yesterday\n"),
            "file 't.txt' line 1: timestamp: expected seconds or 'YYYY-MM-DD HH:MM:SS.fff', got 'yesterday'");
  EXPECT_EQ(err(one + one, "1\n1\n"), "file 't.txt' line 2: time 1 s is not after the previous pose's 1 s");
}

TEST(AlignRead, SecondsParsing) {
  std::int64_t ns = 0;
  ASSERT_TRUE(parse_seconds_ns("12.5", ns));
  EXPECT_EQ(ns, 12'500'000'000);
  ASSERT_TRUE(parse_seconds_ns("-0.25", ns));
  EXPECT_EQ(ns, -250'000'000);
  ASSERT_TRUE(parse_seconds_ns("1e-3", ns));
  EXPECT_EQ(ns, 1'000'000);
  ASSERT_TRUE(parse_seconds_ns("1.0000000004", ns));  // >9 digits: via double, rounded
  EXPECT_EQ(ns, 1'000'000'000);
  for (const char* bad : {"", "nan", "inf", "1.2.3", "-", "1e30", "abc"})
    EXPECT_FALSE(parse_seconds_ns(bad, ns)) << bad;
}

TEST(AlignOptions, ChecksNameTheField) {
  TrajOptions o;
  EXPECT_EQ(o.check(), "");
  o.assoc.t_max_diff_s = -1;
  EXPECT_EQ(o.check(), "assoc.t_max_diff_s = -1: expected a time >= 0 s");
  try {
    evaluate({}, {}, o);
    ADD_FAILURE() << "no OptionError";
  } catch (const OptionError& e) {
    EXPECT_EQ(e.field(), "assoc.t_max_diff_s");
    EXPECT_EQ(e.rest(), " = -1: expected a time >= 0 s");
  }
  o = {};
  o.rpe.delta = 1.5;
  EXPECT_EQ(o.check(), "rpe.delta = 1.5: expected a whole number of frames >= 1");
  o.rpe.unit = DeltaUnit::kMetres;
  EXPECT_EQ(o.check(), "");
  Dof d;
  EXPECT_FALSE(kDofNames.parse("se2", d));
  ASSERT_TRUE(kDofNames.parse("yaw", d));
  EXPECT_EQ(kDofNames.name(d), "yaw");
  EXPECT_EQ(kDofNames.choices(), "se3, sim3, yaw or origin");
  DeltaUnit u = DeltaUnit::kFrames;
  ASSERT_TRUE(kDeltaUnitNames.parse("metres", u));  // an alias
  EXPECT_EQ(u, DeltaUnit::kMetres);
  EXPECT_EQ(kDeltaUnitNames.name(u), "m");
  EXPECT_EQ(kDeltaUnitNames.names(), (std::vector<std::string>{"f", "m"}));
}
