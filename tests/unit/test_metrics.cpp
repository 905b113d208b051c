// ADE/FDE worked out by hand on known trajectories.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>

#include "dgkit/core/error.hpp"
#include "dgkit/metrics/ade.hpp"
#include "synthetic.hpp"

using namespace dgkit;
using namespace dgkit::metrics;
namespace fs = std::filesystem;

namespace {

Dataset two_domains() {
  Dataset ds;
  ds.sequences.push_back(test::make_sequence("a", "sunny", 40, 0.1, test::straight(2.0, 0.0)));
  ds.sequences.push_back(
      test::make_sequence("b", "rain", 40, 0.1, test::straight(4.0, std::numbers::pi / 2, 5, 5)));
  for (const auto& s : ds.sequences) ds.manifest.sequences.push_back(s.info);
  return ds;
}

Predictions from_csv(const std::string& body) {
  const fs::path dir = test::temp_dir("pred");
  std::ofstream(dir / "p.csv") << body;
  Predictions p = read_predictions(dir / "p.csv");
  fs::remove_all(dir);
  return p;
}

}  // namespace

TEST(Metrics, AdeFdeByHand) {
  const Dataset ds = two_domains();
  const Predictions p = from_csv(
      "sequence,index,t,x,y,mode,prob\n"
      "a,0,1.5,3.3,0.4,0,1\n"   // truth (3, 0): error (0.3, 0.4) -> 0.5
      "a,0,3.0,6.0,-1.0,0,1\n"  // truth (6, 0): error (0, -1) -> 1
      "b,2,3.0,11,2,0,1\n"      // truth (12, 0): error (-1, 2) -> sqrt 5
      "b,30,3.0,12,0,0,1\n"     // 3 s after frame 30 is past the end (3.9 s): skipped
      "a,5,0.1875,0.375,0,1,0.7\n"  // most probable mode: exact
      "a,5,0.1875,9,9,0,0.3\n");
  EvalOptions o;
  o.by = GroupBy::kEnv;
  const EvalReport r = evaluate(ds, p, o);
  const double s5 = std::sqrt(5.0);
  EXPECT_EQ(r.all.scored, 3);
  EXPECT_EQ(r.all.skipped, 1);
  EXPECT_EQ(r.all.skipped_by_reason.at("future_incomplete"), 1);
  EXPECT_NEAR(r.all.ade, (0.75 + s5 + 0.0) / 3, 1e-12);
  EXPECT_NEAR(r.all.fde, (1.0 + s5 + 0.0) / 3, 1e-12);
  EXPECT_NEAR(r.all.long_err, (0.15 + 1.0 + 0.0) / 3, 1e-12);
  EXPECT_NEAR(r.all.lat_err, (0.7 + 2.0 + 0.0) / 3, 1e-12);
  ASSERT_EQ(r.groups.size(), 2u);
  EXPECT_NEAR(r.groups.at("sunny").ade, 0.375, 1e-12);
  EXPECT_NEAR(r.groups.at("sunny").fde, 0.5, 1e-12);
  EXPECT_NEAR(r.groups.at("rain").ade, s5, 1e-12);
  EXPECT_EQ(r.groups.at("rain").skipped, 1);
  EXPECT_EQ(r.frames_without_prediction, 80 - 4);
}

TEST(Metrics, LongitudinalLateralFollowTheTrueHeadingAtEachPoint) {
  Dataset ds;
  const double v = 10, rad = 20, w = v / rad;
  ds.sequences.push_back(test::make_sequence("c", "e", 100, 0.05, test::circle(v, rad)));
  // Predict exactly the truth at frame times (1.0 s, 2.0 s) shifted by (1, 0) in the ego frame.
  Predictions p;
  p.file = "mem";
  PredictionSample smp{"c", 0, 0, 1.0, {}};
  for (double t : {1.125, 2.25})
    smp.points.push_back({t, rad * std::sin(w * t) + 1.0, rad * (1 - std::cos(w * t)), 0});
  p.samples.push_back(smp);
  EvalOptions o;
  o.future.points = 8;  // query times k * 3/8: 1.125 and 2.25 among them
  const EvalReport r = evaluate(ds, p, o);
  ASSERT_EQ(r.all.scored, 1);
  EXPECT_NEAR(r.all.ade, 1.0, 3e-3);
  EXPECT_NEAR(r.all.long_err, (std::cos(w * 1.125) + std::abs(std::cos(w * 2.25))) / 2, 3e-3);
  EXPECT_NEAR(r.all.lat_err, (std::sin(w * 1.125) + std::sin(w * 2.25)) / 2, 3e-3);
}

TEST(Metrics, ConstantVelocityBaseline) {
  const Dataset ds = two_domains();
  const Predictions p = predict_constant_velocity(ds, {});
  EXPECT_EQ(p.samples.size(), 80u);
  const EvalReport r = evaluate(ds, p, {});
  EXPECT_NEAR(r.all.ade, 0.0, 1e-9);  // exact on straight lines
  EXPECT_EQ(r.all.scored, 2 * (40 - 30));

  // On a circle the error is the gap between the chord (v t, 0) and the arc, in closed form.
  Dataset c;
  const double v = 10, rad = 40, w = v / rad;
  c.sequences.push_back(test::make_sequence("c", "e", 100, 0.05, test::circle(v, rad)));
  const EvalReport rc = evaluate(c, predict_constant_velocity(c, {}), {});
  double ade = 0;
  for (double t : query_times({}))
    ade += std::hypot(v * t - rad * std::sin(w * t), rad * (1 - std::cos(w * t))) / 16;
  EXPECT_NEAR(rc.all.ade, ade, 3e-3);
  EXPECT_NEAR(rc.all.fde, std::hypot(v * 3 - rad * std::sin(w * 3), rad * (1 - std::cos(w * 3))), 3e-3);
}

TEST(Metrics, PredictionErrorsCarryLineNumbers) {
  const Dataset ds = two_domains();
  try {
    evaluate(ds, from_csv("sequence,index,t,x,y\na,0,3.0,1,1\na,1,0.3,1,1\n"), {});
    FAIL();
  } catch (const DataError& e) {
    EXPECT_EQ(e.line(), 3);
  }
  EXPECT_THROW(from_csv("sequence,index,t,x,y,mode\n"), DataError);  // mode without prob
  EXPECT_THROW(from_csv("sequence,index,t,x,y\na,0,0,1,1\n"), DataError);  // t must be > 0
  EXPECT_THROW(from_csv("sequence,index,t,x,y,mode,prob\na,0,3,1,1,0,0.5\na,0,1.5,1,1,0,0.6\n"),
               DataError);  // prob changes within a mode
  EXPECT_THROW(from_csv(""), DataError);
}
