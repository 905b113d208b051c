// The domain gap (gap.hpp): ratios of a domain's ADE to the reference environment's, paired where
// the drives are, against sums worked out in the test and a bootstrap written here from scratch.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>

#include "dgkit/core/error.hpp"
#include "dgkit/metrics/figures.hpp"
#include "dgkit/metrics/gap.hpp"
#include "dgkit/metrics/plot.hpp"
#include "synthetic.hpp"

using namespace dgkit;
using namespace dgkit::metrics;

namespace {

constexpr int kFrames = 630;  // frames 0..599 have a full 3-s future at 10 Hz
constexpr int kScored = 600;

// One straight drive at 2 m/s, 10 Hz, sequence `seq` in environment env: the future at t is (2 t, 0).
Dataset drive(const std::string& seq, const std::string& env) {
  Dataset ds;
  ds.sequences.push_back(test::make_sequence(seq, env, kFrames, 0.1, test::straight(2.0, 0.0)));
  for (const auto& s : ds.sequences) ds.manifest.sequences.push_back(s.info);
  return ds;
}

// Frames [0, last) of sequence seq predicted err(i) metres ahead of the truth at every point, so
// frame i's ADE is |err(i)|.
Predictions ahead(const std::string& seq, const std::function<double(int)>& err, int last = kScored) {
  PredictionsBuilder b("mem", false);
  for (int i = 0; i < last; ++i)
    for (int k = 1; k <= 16; ++k) {
      const double t = 3.0 * k / 16;
      b.add(seq, i, 0, 1.0, t, 2.0 * t + err(i), 0.0, 0);
    }
  return b.finish();
}

double slow(int i) { return 1.0 + 0.5 * std::sin(i / 40.0); }  // correlated frame to frame
double wobble(int i) { return 0.4 * std::sin(i / 17.0) + 0.3 * std::cos(i / 5.0); }

// Runs scored as score_runs scores them (by env), the datasets kept under their names.
struct Runs {
  ScoredRuns sr;
  explicit Runs(int bootstrap, double block_s = 0) {
    sr.opts.by = GroupBy::kEnv;
    sr.opts.bootstrap = bootstrap;
    sr.opts.block_s = block_s;
  }
  void dataset(const std::string& name, Dataset ds) { sr.datasets.emplace(name, std::move(ds)); }
  // A run of method on dataset, a predictions set per seed.
  void run(const std::string& method, const std::string& dataset, const std::vector<Predictions>& seeds) {
    std::vector<EvalReport> reps;
    for (const auto& p : seeds) reps.push_back(evaluate(sr.datasets.at(dataset), p, sr.opts));
    sr.runs.push_back({method, dataset, "p.csv", {}});
    sr.seeds.push_back(std::move(reps));
  }
};

// sum over frames [0, n) of f.
double sum_of(const std::function<double(int)>& f, int n = kScored) {
  double s = 0;
  for (int i = 0; i < n; ++i) s += f(i);
  return s;
}

// The circular block bootstrap of sum(num) / sum(den) over one sequence of n frames, written out
// from its definition (docs/dgeval.md, "Intervals"): ceil(n / L) blocks at uniform starts, wrapping,
// the last cut to n frames; paired: the same blocks for both, else each its own.
Interval naive_ratio_interval(const std::vector<double>& num, const std::vector<double>& den, std::size_t len,
                              bool paired, int resamples, std::uint64_t seed) {
  const std::size_t n = num.size();
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<std::size_t> start(0, n - 1);
  const auto resample = [&](const std::vector<double>& v, std::vector<std::size_t>& starts) {
    if (starts.empty())
      for (std::size_t c = 0; c < n; c += len) starts.push_back(start(rng));
    double s = 0;
    std::size_t taken = 0;
    for (std::size_t b = 0; b < starts.size(); ++b)
      for (std::size_t j = 0; j < len && taken < n; ++j, ++taken) s += v[(starts[b] + j) % n];
    return s;
  };
  std::vector<double> stats;
  for (int r = 0; r < resamples; ++r) {
    std::vector<std::size_t> starts;
    const double a = resample(num, starts);
    if (!paired) starts.clear();
    stats.push_back(a / resample(den, starts));
  }
  std::sort(stats.begin(), stats.end());
  const auto q = [&](double p) {
    const double pos = p * static_cast<double>(stats.size() - 1);
    const auto lo = static_cast<std::size_t>(pos);
    return stats[lo] + (pos - static_cast<double>(lo)) * (stats[std::min(lo + 1, stats.size() - 1)] - stats[lo]);
  };
  return {q(0.025), q(0.975)};
}

// The fields of the CSV row that starts with prefix (empty when none does).
std::vector<std::string> row(const std::string& csv, const std::string& prefix) {
  const auto at = csv.find("\n" + prefix);
  if (at == std::string::npos) return {};
  const std::string line = csv.substr(at + 1, csv.find('\n', at + 1) - at - 1);
  std::vector<std::string> out;
  std::size_t pos = 0;
  for (std::size_t c; (c = line.find(',', pos)) != std::string::npos; pos = c + 1)
    out.push_back(line.substr(pos, c - pos));
  out.push_back(line.substr(pos));
  return out;
}

std::vector<double> values(const std::function<double(int)>& f) {
  std::vector<double> v;
  for (int i = 0; i < kScored; ++i) v.push_back(f(i));
  return v;
}

}  // namespace

TEST(MetricsGap, TwiceTheErrorsIsRatioTwoWithADegenerateIntervalWhenPaired) {
  Runs r(500);
  r.dataset("in", drive("a", "sunny"));
  r.dataset("out", drive("a", "fog"));  // the same drive in another appearance
  r.run("M", "in", {ahead("a", slow)});
  r.run("M", "out", {ahead("a", [](int i) { return 2 * slow(i); })});
  const GapTable t = gap_table(r.sr, TableMetric::kAde, "sunny");
  EXPECT_EQ(t.domains, std::vector<std::string>{"fog"});  // the reference is no test domain
  const GapCell& c = t.cells.at({"M", "fog"});
  EXPECT_TRUE(c.paired);
  EXPECT_TRUE(c.same_seeds);
  EXPECT_EQ(c.frames, kScored);
  EXPECT_EQ(c.reference_frames, kScored);
  EXPECT_NEAR(c.ratio, 2.0, 1e-12);
  // Every resample draws the same frames for both parts: 2 e / e, whatever the frames.
  EXPECT_NEAR(c.ci.lo, 2.0, 1e-12);
  EXPECT_NEAR(c.ci.hi, 2.0, 1e-12);
}

TEST(MetricsGap, PairedSeedsCancelTheSeedSpreadAndTheRatioIsTheSumsOfTheSeeds) {
  Runs r(400);
  r.dataset("in", drive("a", "sunny"));
  r.dataset("out", drive("a", "fog"));
  const std::vector<double> scale{0.8, 1.0, 1.5};  // three seeds of very different quality
  std::vector<Predictions> in, out, out_noisy;
  for (double s : scale) {
    in.push_back(ahead("a", [s](int i) { return s * slow(i); }));
    out.push_back(ahead("a", [s](int i) { return 2 * s * slow(i); }));
    out_noisy.push_back(ahead("a", [s](int i) { return 2 * s * slow(i) + 0.5 + wobble(i); }));
  }
  r.run("M", "in", in);
  r.run("M", "out", out);
  const GapCell& c = gap_table(r.sr, TableMetric::kAde, "sunny").cells.at({"M", "fog"});
  EXPECT_EQ(c.seeds, 3);
  EXPECT_TRUE(c.same_seeds);
  EXPECT_NEAR(c.ratio, 2.0, 1e-12);
  EXPECT_NEAR(c.ci.lo, 2.0, 1e-12);  // seed k of both parts drawn together: 2 s_k e / s_k e
  EXPECT_NEAR(c.ci.hi, 2.0, 1e-12);
  // Not proportional: the ratio of the means over seeds, (sum_k sum_i out) / (sum_k sum_i in).
  Runs n(400);
  n.dataset("in", drive("a", "sunny"));
  n.dataset("out", drive("a", "fog"));
  n.run("M", "in", in);
  n.run("M", "out", out_noisy);
  const GapCell& d = gap_table(n.sr, TableMetric::kAde, "sunny").cells.at({"M", "fog"});
  double num = 0, den = 0;
  for (double s : scale) {
    num += sum_of([s](int i) { return std::abs(2 * s * slow(i) + 0.5 + wobble(i)); });
    den += sum_of([s](int i) { return s * slow(i); });
  }
  EXPECT_NEAR(d.ratio, num / den, 1e-12);
  EXPECT_LT(d.ci.lo, d.ratio);
  EXPECT_GT(d.ci.hi, d.ratio);
}

TEST(MetricsGap, UnpairedDrivesAreResampledIndependentlyAndGiveAWiderInterval) {
  const auto dom = [](int i) { return 2 * slow(i) + wobble(i); };
  const auto score = [&](const std::string& dom_seq) {
    Runs r(2000);
    r.dataset("in", drive("a", "sunny"));
    r.dataset("out", drive(dom_seq, "fog"));
    r.run("M", "in", {ahead("a", slow)});
    r.run("M", "out", {ahead(dom_seq, dom)});
    return gap_table(r.sr, TableMetric::kAde, "sunny").cells.at({"M", "fog"});
  };
  const GapCell paired = score("a"), unpaired = score("b");  // "b": another drive with the same errors
  EXPECT_TRUE(paired.paired);
  EXPECT_FALSE(unpaired.paired);
  EXPECT_FALSE(unpaired.same_seeds);
  const double expected = sum_of(dom) / sum_of(slow);  // the same frames' sums either way
  EXPECT_NEAR(paired.ratio, expected, 1e-12);
  EXPECT_NEAR(unpaired.ratio, expected, 1e-12);
  for (const GapCell* c : {&paired, &unpaired}) {
    EXPECT_LT(c->ci.lo, c->ratio);
    EXPECT_GT(c->ci.hi, c->ratio);
  }
  // The errors of the two parts move together along the drive: pairing cancels that.
  EXPECT_GT(unpaired.ci.hi - unpaired.ci.lo, 2 * (paired.ci.hi - paired.ci.lo));
}

TEST(MetricsGap, IntervalsAgreeWithABlockBootstrapWrittenFromItsDefinition) {
  const auto dom = [](int i) { return 2 * slow(i) + wobble(i); };
  const int resamples = 4000;
  for (const bool paired : {true, false}) {
    Runs r(resamples, 3.0);  // blocks of 3 s: 30 frames
    r.dataset("in", drive("a", "sunny"));
    r.dataset("out", drive(paired ? "a" : "b", "fog"));
    r.run("M", "in", {ahead("a", slow)});
    r.run("M", "out", {ahead(paired ? "a" : "b", dom)});
    const GapCell c = gap_table(r.sr, TableMetric::kAde, "sunny").cells.at({"M", "fog"});
    ASSERT_EQ(c.paired, paired);
    const Interval want = naive_ratio_interval(values(dom), values(slow), 30, paired, resamples, 12345);
    const double width = want.hi - want.lo;
    EXPECT_NEAR(c.ci.lo, want.lo, 0.08 * width) << (paired ? "paired" : "unpaired");
    EXPECT_NEAR(c.ci.hi, want.hi, 0.08 * width) << (paired ? "paired" : "unpaired");
  }
}

TEST(MetricsGap, PairedDomainOnPartOfTheReferenceDividesByTheSameFrames) {
  Runs r(200);
  r.dataset("in", drive("a", "sunny"));
  r.dataset("out", drive("a", "fog"));
  r.run("M", "in", {ahead("a", slow)});
  r.run("M", "out",
        {ahead(
            "a", [](int i) { return 3 * slow(i); }, 250)});  // the first 250 frames only
  r.run("N", "in", {ahead("a", slow, 250)});                 // a reference of 250 frames
  r.run("N", "out", {ahead("a", [](int i) { return 3 * slow(i); })});
  const GapTable t = gap_table(r.sr, TableMetric::kAde, "sunny");
  const GapCell& m = t.cells.at({"M", "fog"});
  EXPECT_TRUE(m.paired);
  EXPECT_EQ(m.frames, 250);
  EXPECT_EQ(m.reference_frames, 250);
  EXPECT_NEAR(m.ratio, 3.0, 1e-12);
  const GapCell& n = t.cells.at({"N", "fog"});  // domain frames the reference lacks: unpaired
  EXPECT_FALSE(n.paired);
  EXPECT_EQ(n.frames, kScored);
  EXPECT_EQ(n.reference_frames, 250);
  EXPECT_NEAR(n.ratio, (3 * sum_of(slow) / kScored) / (sum_of(slow, 250) / 250), 1e-12);
}

TEST(MetricsGap, DifferencesToAReferenceMethodArePairedOnTheFramesBothScore) {
  Runs r(300);
  r.dataset("in", drive("a", "sunny"));
  r.dataset("out", drive("a", "fog"));
  r.run("base", "in", {ahead("a", slow)});
  r.run("base", "out", {ahead("a", [](int i) { return 3 * slow(i); })});
  r.run("ours", "in", {ahead("a", [](int i) { return 0.5 + slow(i); })});
  r.run("ours", "out",
        {ahead(
            "a", [](int i) { return 2 * (0.5 + slow(i)); }, 400)});
  const GapTable t = gap_table(r.sr, TableMetric::kAde, "sunny", "base");
  EXPECT_FALSE(t.diffs.contains({"base", "fog"}));
  const GapDiff& d = t.diffs.at({"ours", "fog"});
  EXPECT_TRUE(d.paired);
  EXPECT_EQ(d.frames, 400);  // ours predicts 400 frames of fog
  EXPECT_NEAR(d.value, 2.0 - 3.0, 1e-12);
  EXPECT_NEAR(d.ci.lo, -1.0, 1e-12);  // both ratios exact on every resample
  EXPECT_NEAR(d.ci.hi, -1.0, 1e-12);
  EXPECT_TRUE(d.excludes_zero());
  // Not proportional: each ratio on the 400 frames, (sum out) / (sum in).
  Runs u(300);
  u.dataset("in", drive("a", "sunny"));
  u.dataset("out", drive("a", "fog"));
  const auto base_out = [](int i) { return 3 * slow(i) + wobble(i) + 0.8; };
  u.run("base", "in", {ahead("a", slow)});
  u.run("base", "out", {ahead("a", base_out)});
  u.run("ours", "in", {ahead("a", [](int i) { return 0.5 + slow(i); })});
  u.run("ours", "out", {ahead("a", slow, 400)});
  const GapDiff& e = gap_table(u.sr, TableMetric::kAde, "sunny", "base").diffs.at({"ours", "fog"});
  const double want =
      sum_of(slow, 400) / sum_of([](int i) { return 0.5 + slow(i); }, 400) - sum_of(base_out, 400) / sum_of(slow, 400);
  EXPECT_NEAR(e.value, want, 1e-12);
  EXPECT_LT(e.ci.hi, 0);
  EXPECT_GT(e.ci.hi, e.value);
  EXPECT_LT(e.ci.lo, e.value);
}

TEST(MetricsGap, ReferencesThatNoRunOrMethodHasAreUsageErrors) {
  Runs r(0);
  r.dataset("in", drive("a", "sunny"));
  r.dataset("out", drive("a", "fog"));
  r.run("M", "in", {ahead("a", slow)});
  r.run("M", "out", {ahead("a", slow)});
  EXPECT_THROW(gap_table(r.sr, TableMetric::kAde, "rain"), OptionError);
  EXPECT_THROW(gap_table(r.sr, TableMetric::kAde, "sunny", "nobody"), OptionError);
  const GapCell& c = gap_table(r.sr, TableMetric::kAde, "sunny").cells.at({"M", "fog"});
  EXPECT_NEAR(c.ratio, 1.0, 1e-12);
  EXPECT_TRUE(std::isnan(c.ci.lo));  // no resamples: no interval
  Runs only(0);
  only.dataset("in", drive("a", "sunny"));
  only.run("M", "in", {ahead("a", slow)});
  EXPECT_THROW(gap_table(only.sr, TableMetric::kAde, "sunny"), UsageError);  // no test domain
  r.run("N", "out", {ahead("a", slow)});                                     // N has no run on the reference
  EXPECT_THROW(gap_table(r.sr, TableMetric::kAde, "sunny"), UsageError);
  r.run("M", "out", {ahead("a", slow)});  // M twice on fog
  EXPECT_THROW(gap_table(r.sr, TableMetric::kAde, "sunny"), UsageError);
}

TEST(MetricsGap, CsvColumnsAndTheFigureWithALineAtOne) {
  Runs r(100);
  r.dataset("in", drive("a", "sunny"));
  r.dataset("out", drive("a", "fog"));
  r.dataset("other", drive("b", "night"));
  for (const std::string m : {"A", "B"}) {
    r.run(m, "in", {ahead("a", slow)});
    r.run(m, "out", {ahead("a", [](int i) { return 2 * slow(i); })});
    r.run(m, "other", {ahead("b", slow)});
  }
  const GapTable t = gap_table(r.sr, TableMetric::kAde, "sunny", "A");
  const std::string csv = gap_csv(t);
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "method,domain,reference,metric,ratio,ci_lo,ci_hi,paired,frames,seeds,vs,diff,diff_lo,diff_hi,diff_frames,"
            "diff_paired,diff_excludes_zero");
  const auto af = row(csv, "A,fog,"), bf = row(csv, "B,fog,"), bn = row(csv, "B,night,");
  ASSERT_EQ(af.size(), 17u);
  ASSERT_EQ(bn.size(), 17u);
  for (std::size_t i : {4, 5, 6}) EXPECT_NEAR(std::stod(af[i]), 2.0, 1e-12) << i;  // ratio, ci_lo, ci_hi
  EXPECT_EQ(af[2] + af[3] + af[7] + af[8] + af[9], "sunnyade16001");               // reference .. seeds
  for (std::size_t i = 10; i < 17; ++i) EXPECT_EQ(af[i], "") << i;                 // A is the vs method
  EXPECT_EQ(bf[10], "A");
  for (std::size_t i : {11, 12, 13}) EXPECT_NEAR(std::stod(bf[i]), 0.0, 1e-12) << i;  // diff, diff_lo, diff_hi
  EXPECT_EQ(bf[14] + bf[15] + bf[16], "60010");
  EXPECT_NEAR(std::stod(bn[4]), 1.0, 1e-12);  // night: another drive, unpaired, its difference too
  EXPECT_EQ(bn[7] + "," + bn[15], "0,0");
  const GapTable plain = gap_table(r.sr, TableMetric::kAde, "sunny");
  EXPECT_EQ(gap_csv(plain).substr(0, gap_csv(plain).find('\n')),
            "method,domain,reference,metric,ratio,ci_lo,ci_hi,paired,frames,seeds");
  const std::string html = gap_html(plain);
  EXPECT_NE(html.find("<table class=\"gap\" id=\"gap-ade\">"), std::string::npos);
  EXPECT_NE(html.find("data-paired=\"1\">2.000 <span class=\"ci\">[2.000, 2.000]</span></td>"), std::string::npos)
      << html;
  EXPECT_NE(html.find("data-paired=\"0\""), std::string::npos);
  const Figure fig = gap_figure(t);
  const plot::Image img = plot::decode_png(fig.png);
  EXPECT_EQ(img.width, 900);
  EXPECT_EQ(img.height, 2 * 540);  // the ratios, and the differences below
  EXPECT_EQ(fig.csv, csv);
}

TEST(MetricsGap, ChartsDrawTheirReferenceLines) {
  plot::Chart c;
  c.bars = true;
  c.categories = {"x"};
  c.series.push_back({"s", {0}, {0.4}, {}, {}, false, false, -1});
  c.hlines = {1.0};
  const plot::Layout L = plot::layout(c, c.width, c.height);
  EXPECT_GE(L.ymax, 1.0);  // the line is inside the range
  const plot::Image img = plot::decode_png(plot::render_chart(c));
  const auto v = static_cast<std::size_t>(std::floor(L.py(1.0)));
  int dark = 0, n = 0;
  for (auto u = static_cast<std::size_t>(L.left + 2); u + 2 < static_cast<std::size_t>(L.right); ++u, ++n) {
    const std::uint8_t* p = img.bgr.data() + (v * static_cast<std::size_t>(img.width) + u) * 3;
    dark += p[0] < 128 && p[1] < 128 && p[2] < 128 ? 1 : 0;
  }
  EXPECT_GT(dark, n / 3);  // dashed: 6 on, 4 off
  EXPECT_LT(dark, n);
}
