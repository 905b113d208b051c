// The stages of metrics::evaluate() (metrics/src/ade_stages.hpp), the predictions reader's and
// the option checks and name tables of the metrics, each on its own.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "ade_stages.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/metrics/ade.hpp"
#include "predictions_stages.hpp"
#include "synthetic.hpp"

using namespace dgkit;
using namespace dgkit::metrics;
using namespace dgkit::metrics::detail;

namespace {

Dataset three_sequences() {
  Dataset ds;
  ds.sequences.push_back(test::make_sequence("b", "sunny", 20, 0.1, test::straight(2.0, 0.0)));
  ds.sequences.push_back(test::make_sequence("a", "rain", 20, 0.1, test::straight(2.0, 0.0)));
  ds.sequences.push_back(test::make_sequence("c", "sunny", 20, 0.1, test::straight(2.0, 0.0)));
  return ds;
}

PredictionSample sample(const std::string& seq, std::int64_t index, std::int64_t mode, double prob,
                        std::vector<PredictionPoint> points) {
  return {seq, index, mode, prob, std::move(points)};
}

// A future of valid points at x = 1, 2, ..., heading along x.
std::vector<FuturePoint> straight_future(int n) {
  std::vector<FuturePoint> gt(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    gt[static_cast<std::size_t>(k)].x = k + 1;
    gt[static_cast<std::size_t>(k)].valid = true;
  }
  return gt;
}

std::string option_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const OptionError& e) {
    return e.field() + "|" + e.what();
  }
  return "no OptionError";
}

}  // namespace

TEST(EvaluateStages, PlacePredictionsSortsByDatasetOrderAndKeepsModesTogether) {
  const Dataset ds = three_sequences();
  Predictions p;
  p.file = "p.csv";
  p.samples = {sample("c", 3, 0, 1, {{1, 0, 0, 2}}), sample("b", 5, 1, 0.4, {{1, 0, 0, 3}}),
               sample("b", 5, 0, 0.6, {{1, 0, 0, 4}}), sample("b", 1, 0, 1, {{1, 0, 0, 5}})};
  const Placed placed = place_predictions(ds, p);
  ASSERT_EQ(placed.frames(), 3u);
  EXPECT_EQ(placed.starts, (std::vector<std::size_t>{0, 1, 3, 4}));
  EXPECT_EQ(placed.entries[0].frame, 1);          // b/1 first: b is sequence 0
  EXPECT_EQ(placed.entries[1].s, &p.samples[1]);  // b/5, file order kept within the frame
  EXPECT_EQ(placed.entries[2].s, &p.samples[2]);
  EXPECT_EQ(placed.entries[3].seq, 2u);  // c
}

TEST(EvaluateStages, PlacePredictionsNamesTheBadLine) {
  const Dataset ds = three_sequences();
  Predictions p;
  p.file = "p.csv";
  p.samples = {sample("x", 0, 0, 1, {{1, 0, 0, 7}})};
  try {
    place_predictions(ds, p);
    FAIL();
  } catch (const DataError& e) {
    EXPECT_EQ(e.line(), 7);
    EXPECT_NE(std::string(e.what()).find("sequence 'x' is not in the dataset"), std::string::npos) << e.what();
  }
  p.samples = {sample("a", 20, 0, 1, {{1, 0, 0, 9}})};
  EXPECT_THROW(place_predictions(ds, p), DataError);
  p.samples = {sample("a", 2, 0, 1, {})};
  EXPECT_THROW(place_predictions(ds, p), DataError);
}

TEST(EvaluateStages, GroupsPerEnvSequenceTurnOrNone) {
  const Dataset ds = three_sequences();
  Groups g = make_groups(ds, GroupBy::kEnv);
  EXPECT_EQ(g.keys, (std::vector<std::string>{"rain", "sunny"}));
  EXPECT_EQ(g.of_sequence, (std::vector<std::uint32_t>{1, 0, 1}));
  g = make_groups(ds, GroupBy::kSequence);
  EXPECT_EQ(g.keys, (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(g.of_sequence, (std::vector<std::uint32_t>{1, 0, 2}));
  EXPECT_EQ(make_groups(ds, GroupBy::kTurn).keys, (std::vector<std::string>{"left", "right", "straight", "unknown"}));
  EXPECT_EQ(make_groups(ds, GroupBy::kNone).keys, (std::vector<std::string>{""}));
}

TEST(EvaluateStages, MatchQueryTimeWithinTolerance) {
  const std::vector<double> qt = query_times({});  // 16 points over 3 s: 0.1875 s apart
  EXPECT_EQ(match_query_time(0.1875, qt, 3.0, 1e-3), 0);
  EXPECT_EQ(match_query_time(3.0, qt, 3.0, 1e-3), 15);
  EXPECT_EQ(match_query_time(0.1880, qt, 3.0, 1e-3), 0);
  EXPECT_EQ(match_query_time(0.2, qt, 3.0, 1e-3), -1);   // nearest 0.1875, too far
  EXPECT_EQ(match_query_time(0.05, qt, 3.0, 1e-1), -1);  // nearest k = 0: no query time
  EXPECT_EQ(match_query_time(3.1875, qt, 3.0, 1e-3), -1);
}

TEST(EvaluateStages, ModeErrorsByHandAndMasks) {
  std::vector<FuturePoint> gt = straight_future(2);
  const PredictionSample s = sample("a", 0, 0, 1, {{1, 1, 1, 0}, {2, 2, -3, 0}});  // errors (0,1), (0,-3)
  ModeErrors e = mode_errors(s, {0, 1}, gt, Mask::kValid);
  ASSERT_TRUE(e.usable);
  EXPECT_DOUBLE_EQ(e.ade, 2.0);
  EXPECT_DOUBLE_EQ(e.fde, 3.0);
  EXPECT_DOUBLE_EQ(e.maxerr, 3.0);
  EXPECT_DOUBLE_EQ(e.lat, 2.0);  // across the heading (x)
  EXPECT_DOUBLE_EQ(e.lon, 0.0);
  EXPECT_DOUBLE_EQ(e.dy, 2.0);
  gt[1].valid = false;
  EXPECT_FALSE(mode_errors(s, {0, 1}, gt, Mask::kValid).usable);  // the final point is invalid
  e = mode_errors(s, {0, 1}, gt, Mask::kL5kit);
  ASSERT_TRUE(e.usable);
  EXPECT_DOUBLE_EQ(e.ade, 0.5);  // 1 over both points
  EXPECT_DOUBLE_EQ(e.fde, 0.0);
}

TEST(EvaluateStages, ScoreFrameUsesTheMostProbableModeAndAllForMinima) {
  const std::vector<double> qt{1.5, 3.0};
  std::vector<FuturePoint> gt(2);
  gt[0] = {1.5, 3, 0, 0, 1, 0, true};
  gt[1] = {3.0, 6, 0, 0, 1, 0, true};
  const std::vector<PredictionSample> modes{sample("a", 0, 1, 0.3, {{1.5, 3, 0, 0}, {3, 6, 3, 0}}),
                                            sample("a", 0, 0, 0.5, {{1.5, 3, 1, 0}, {3, 6, 1, 0}}),
                                            sample("a", 0, 2, 0.2, {{1.5, 3, 2.5, 0}, {3, 6, 0.5, 0}})};
  std::vector<Entry> entries;
  for (const auto& m : modes) entries.push_back({0, 0, &m});
  EvalOptions o;
  o.future.points = 2;
  o.future.horizon_s = 3.0;
  SampleResult r;
  const FrameScore fs = score_frame(entries.data(), entries.data() + 3, gt, qt, o, r);
  ASSERT_EQ(fs.status, FrameStatus::kScored);
  EXPECT_EQ(fs.best, &modes[1]);
  EXPECT_EQ(fs.best_qi, (std::vector<int>{0, 1}));
  EXPECT_EQ(r.modes, 3);
  EXPECT_DOUBLE_EQ(r.ade, 1.0);
  EXPECT_DOUBLE_EQ(r.minfde, 0.5);
  EXPECT_DOUBLE_EQ(r.minade, 1.5);  // argoverse: the min-FDE mode's ADE
  EXPECT_DOUBLE_EQ(r.brier, 0.5 + 0.8 * 0.8);
  EXPECT_FALSE(r.miss);

  const std::vector<PredictionSample> bad{sample("a", 0, 0, 1, {{1.5, 3, 0, 0}, {2.0, 6, 0, 12}})};
  const Entry e{0, 0, &bad[0]};
  const FrameScore fb = score_frame(&e, &e + 1, gt, qt, o, r);
  EXPECT_EQ(fb.status, FrameStatus::kNoQueryTime);
  ASSERT_NE(fb.bad, nullptr);
  EXPECT_EQ(fb.bad->line, 12);
  gt[1].valid = false;
  EXPECT_EQ(score_frame(entries.data(), entries.data() + 3, gt, qt, o, r).status, FrameStatus::kFutureIncomplete);
  o.mask = Mask::kL5kit;
  gt[0].valid = false;
  EXPECT_EQ(score_frame(entries.data(), entries.data() + 3, gt, qt, o, r).status, FrameStatus::kNoValidFuture);
}

TEST(EvaluateStages, ChunksCoverTheFramesInOrder) {
  const auto c = make_chunks(5000, 2048);
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c[0].begin, 0u);
  EXPECT_EQ(c[1].begin, 2048u);
  EXPECT_EQ(c[2].end, 5000u);
  EXPECT_TRUE(make_chunks(0, 2048).empty());
}

TEST(EvaluateStages, MergeKeepAndAddCountEveryGroup) {
  std::vector<Chunk> chunks(2);
  chunks[0].h_sum = {1, 2, 10, 20};  // 2 groups x 2 query times
  chunks[0].h_n = {1, 1, 1, 1};
  chunks[1].h_sum = {3, 0, 0, 5};
  chunks[1].h_n = {1, 0, 0, 1};
  Merged m = merge_horizons(chunks, 2, 2);
  EXPECT_EQ(m.groups[0].h_sum, (std::vector<double>{4, 2}));
  EXPECT_EQ(m.groups[1].h_n, (std::vector<std::int64_t>{1, 2}));
  EXPECT_EQ(m.all.h_sum, (std::vector<double>{14, 27}));

  std::vector<SampleResult> results(3);
  results[0].group = 1;
  results[0].index = 4;
  results[1].group = 0;
  results[2].group = 1;
  results[2].index = 9;
  results[2].modes = 3;
  keep_scored(results, {FrameStatus::kScored, FrameStatus::kFutureIncomplete, FrameStatus::kScored}, m);
  ASSERT_EQ(results.size(), 2u);
  EXPECT_EQ(results[1].index, 9);
  EXPECT_EQ(m.all.skipped.at("future_incomplete"), 1);
  EXPECT_EQ(m.groups[0].skipped.at("future_incomplete"), 1);
  add_samples(results, m);
  EXPECT_EQ(m.all.samples.size(), 2u);
  EXPECT_EQ(m.groups[1].samples.size(), 2u);
  EXPECT_EQ(m.groups[1].k, 3);
  EXPECT_TRUE(m.groups[0].samples.empty());
}

TEST(EvaluateStages, PercentileIntervalAndSeededBootstrap) {
  const Interval ci = percentile_interval({4, 0, 1, 2, 3});  // sorted 0..4: positions 0.1 and 3.9
  EXPECT_DOUBLE_EQ(ci.lo, 0.1);
  EXPECT_DOUBLE_EQ(ci.hi, 3.9);
  EXPECT_TRUE(std::isnan(percentile_interval({}).lo));

  std::vector<SampleResult> rs(40);
  for (std::size_t i = 0; i < rs.size(); ++i) {
    rs[i].sequence = i < 20 ? 0 : 1;
    rs[i].ade = rs[i].fde = rs[i].minade = rs[i].minfde = double(i % 10);
  }
  Accum a;
  for (const auto& r : rs) a.samples.push_back(&r);
  const std::vector<double> rates{10.0, 10.0};
  for (IntervalMethod method : {IntervalMethod::kBlock, IntervalMethod::kIid}) {
    EvalOptions o;
    o.bootstrap = 200;
    o.interval = method;
    o.future.horizon_s = 0.5;  // blocks of 5 frames at 10 Hz
    Metrics m1, m2, none;
    bootstrap_intervals(a, o, 7, rates, m1);
    bootstrap_intervals(a, o, 7, rates, m2);
    EXPECT_EQ(m1.ade_ci.lo, m2.ade_ci.lo);
    EXPECT_LT(m1.ade_ci.lo, 4.5);
    EXPECT_GT(m1.ade_ci.hi, 4.5);
    EXPECT_EQ(m1.ade_ci.lo, m1.minfde_ci.lo);  // the same draws for every figure
    if (method == IntervalMethod::kBlock)
      EXPECT_DOUBLE_EQ(m1.ci_block_s, 0.5);
    else
      EXPECT_TRUE(std::isnan(m1.ci_block_s));
    o.bootstrap = 0;
    bootstrap_intervals(a, o, 7, rates, none);
    EXPECT_TRUE(std::isnan(none.ade_ci.lo));
  }
}

TEST(EvaluateStages, LayoutFollowsTheSequencesOfTheSamples) {
  std::vector<SampleResult> rs(5);
  rs[0].sequence = rs[1].sequence = 2;
  rs[2].sequence = rs[3].sequence = rs[4].sequence = 4;
  std::vector<const SampleResult*> v;
  for (const auto& r : rs) v.push_back(&r);
  const SeriesLayout l = layout_of(v, {1, 1, 16, 1, 20});
  EXPECT_EQ(l.starts, (std::vector<std::size_t>{0, 2, 5}));
  EXPECT_EQ(l.rate_hz, (std::vector<double>{16, 20}));
}

TEST(EvaluateStages, FinishMeansCountsAndHorizon) {
  std::vector<SampleResult> rs(2);
  rs[0].ade = 1;
  rs[1].ade = 3;
  rs[1].miss = true;
  Accum a;
  for (const auto& r : rs) a.samples.push_back(&r);
  a.skipped["future_incomplete"] = 2;
  a.k = 1;
  a.h_sum = {4, 0};
  a.h_n = {2, 0};
  const Metrics m = finish(a, {1.5, 3.0}, {}, 1, {10.0});
  EXPECT_DOUBLE_EQ(m.ade, 2.0);
  EXPECT_DOUBLE_EQ(m.miss_rate, 0.5);
  EXPECT_EQ(m.scored, 2);
  EXPECT_EQ(m.skipped, 2);
  EXPECT_DOUBLE_EQ(m.horizon_err[0], 2.0);
  EXPECT_TRUE(std::isnan(m.horizon_err[1]));
  EXPECT_TRUE(std::isnan(m.ade_ci.lo));  // no bootstrap by default
  const Metrics empty = finish(Accum{}, {1.5, 3.0}, {}, 1, {10.0});
  EXPECT_EQ(empty.horizon_n, (std::vector<std::int64_t>{0, 0}));
  EXPECT_TRUE(std::isnan(empty.ade));
}

TEST(EvaluateStages, NoQueryTimeMessageStatesTheFuture) {
  EXPECT_EQ(no_query_time_message(0.2, {}),
            "t 0.2 s matches no ground-truth query time (16 points over 3 s, tolerance 0.001 s)");
}

TEST(PredictionsStages, HeaderColumnsInAnyOrder) {
  const PredictionColumns c = parse_prediction_header("y, x ,t,extra,index,sequence", "p.csv");
  EXPECT_EQ(c.y, 0);
  EXPECT_EQ(c.x, 1);
  EXPECT_EQ(c.sequence, 5);
  EXPECT_EQ(c.count, 6u);
  EXPECT_FALSE(c.modes());
  EXPECT_TRUE(parse_prediction_header("sequence,index,t,x,y,prob,mode", "p.csv").modes());
  EXPECT_THROW(parse_prediction_header("sequence,index,t,x", "p.csv"), DataError);
  EXPECT_THROW(parse_prediction_header("sequence,index,t,x,y,t", "p.csv"), DataError);
  EXPECT_THROW(parse_prediction_header("sequence,index,t,x,y,mode", "p.csv"), DataError);
}

TEST(PredictionsStages, RowsCheckFieldsAndNumbers) {
  const PredictionColumns c = parse_prediction_header("sequence,index,t,x,y", "p.csv");
  PredictionsBuilder rows("p.csv", false);
  parse_prediction_row("a, 3 ,0.5,1,2", c, "p.csv", 2, rows);
  const Predictions p = rows.finish();
  ASSERT_EQ(p.samples.size(), 1u);
  EXPECT_EQ(p.samples[0].index, 3);
  EXPECT_EQ(p.samples[0].points[0].line, 2);
  PredictionsBuilder more("p.csv", false);
  try {
    parse_prediction_row("a,x,0.5,1,2", c, "p.csv", 4, more);
    FAIL();
  } catch (const DataError& e) {
    EXPECT_EQ(std::string(e.what()), "file 'p.csv' line 4: column 'index': expected an integer, got 'x'");
  }
  EXPECT_THROW(parse_prediction_row("a,1,0.5,1", c, "p.csv", 5, more), DataError);
  EXPECT_THROW(parse_prediction_row(",1,0.5,1,2", c, "p.csv", 6, more), DataError);
  EXPECT_THROW(parse_prediction_row("a,1,inf,1,2", c, "p.csv", 7, more), DataError);
}

TEST(PredictionsStages, MoreProbableBreaksTiesByMode) {
  EXPECT_TRUE(more_probable(sample("a", 0, 3, 0.6, {}), sample("a", 0, 1, 0.4, {})));
  EXPECT_TRUE(more_probable(sample("a", 0, 1, 0.5, {}), sample("a", 0, 2, 0.5, {})));
  EXPECT_FALSE(more_probable(sample("a", 0, 2, 0.5, {}), sample("a", 0, 1, 0.5, {})));
}

TEST(MetricsOptions, ChecksNameTheFieldNotAFlag) {
  EvalOptions o;
  EXPECT_EQ(o.check(), "");
  o.t_tolerance_s = 0;
  EXPECT_EQ(o.check(), "t_tolerance_s = 0: expected a positive number of seconds");
  o = {};
  o.miss_threshold_m = -1.5;
  EXPECT_EQ(o.check(), "miss_threshold_m = -1.5: expected a positive distance in metres");
  o = {};
  o.turn_threshold_rad = 0;
  EXPECT_EQ(o.check(), "turn_threshold_rad = 0: expected a positive angle");
  o = {};
  o.bootstrap = -1;
  EXPECT_EQ(o.check(), "bootstrap = -1: expected 0..100000 resamples");
  const Dataset ds = three_sequences();
  EXPECT_EQ(option_error([&] { evaluate(ds, {}, o); }), "bootstrap|bootstrap = -1: expected 0..100000 resamples");
}

TEST(MetricsOptions, BaselinesByEnumAndName) {
  const Dataset ds = three_sequences();
  EXPECT_EQ(predict_baseline(ds, Baseline::kCv, {}).file, "<constant-velocity baseline>");
  EXPECT_EQ(predict_baseline(ds, "ca", {}).file, "<constant-acceleration baseline>");
  EXPECT_TRUE(is_baseline("cv"));
  EXPECT_FALSE(is_baseline("cx"));
  EXPECT_EQ(option_error([&] { predict_baseline(ds, "cx", {}); }),
            "baseline|baseline = cx: expected cv (constant velocity) or ca (constant acceleration)");
  EXPECT_EQ(option_error([&] { predict_baseline(ds, Baseline::kCa, {}, 0.0); }),
            "accel_window_s|accel_window_s = 0: must be in (0, 10] s");
}

TEST(MetricsOptions, NameTablesParseAndPrint) {
  GroupBy g = GroupBy::kEnv;
  EXPECT_TRUE(parse_group_by("", g));
  EXPECT_EQ(g, GroupBy::kNone);
  EXPECT_TRUE(parse_group_by("turn", g));
  EXPECT_EQ(to_string(g), "turn");
  EXPECT_TRUE(parse_group_by("tag", g));
  EXPECT_EQ(g, GroupBy::kTag);
  EXPECT_FALSE(parse_group_by("weather", g));
  EXPECT_EQ(kGroupBys.choices(), "none, env, sequence, turn or tag");
  Mask m;
  EXPECT_TRUE(parse_mask("l5kit", m));
  EXPECT_EQ(to_string(m), "l5kit");
  EXPECT_EQ(to_string(MinAde::kNuscenes), "nuscenes");
  EXPECT_EQ(to_string(Miss::kMax), "max");
  EXPECT_EQ(kTurnClasses.names(), (std::vector<std::string>{"left", "right", "straight", "unknown"}));
  EXPECT_EQ(kSkipReasons.name(SkipReason::kNoValidFuture), "no_valid_future");
  const ReadOptions ro = metrics_read_options();
  EXPECT_FALSE(ro.verify_checksums);
  EXPECT_FALSE(ro.check_images);
}
