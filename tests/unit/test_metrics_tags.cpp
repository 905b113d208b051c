// Frame tags (tags.hpp): the files, their join to a dataset's frames by index or time, and the
// metrics per tag (--by tag) against means worked out in the test.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <memory>

#include "dgkit/core/error.hpp"
#include "dgkit/metrics/ade.hpp"
#include "dgkit/metrics/compare.hpp"
#include "dgkit/metrics/tags.hpp"
#include "synthetic.hpp"

using namespace dgkit;
using namespace dgkit::metrics;

namespace {

constexpr std::int64_t kT0 = 1'000'000'000'000'000'000LL;  // make_sequence's first t_ns
constexpr std::int64_t kDt = 100'000'000;                  // 10 Hz

// Two straight drives at 2 m/s, 10 Hz, of 230 frames ("a", "b"), in environment env.
Dataset two_drives(const std::string& env = "sunny") {
  Dataset ds;
  for (const char* name : {"a", "b"})
    ds.sequences.push_back(test::make_sequence(name, env, 230, 0.1, test::straight(2.0, 0.0)));
  for (const auto& s : ds.sequences) ds.manifest.sequences.push_back(s.info);
  return ds;
}

// Frames 0..199 of both drives predicted err(seq, i) metres ahead of the truth at every point (the
// frame's ADE and FDE are |err|).
Predictions ahead(const std::function<double(int, int)>& err) {
  PredictionsBuilder b("mem", false);
  for (int s = 0; s < 2; ++s)
    for (int i = 0; i < 200; ++i)
      for (int k = 1; k <= 16; ++k) {
        const double t = 3.0 * k / 16;
        b.add(s == 0 ? "a" : "b", i, 0, 1.0, t, 2.0 * t + err(s, i), 0.0, 0);
      }
  return b.finish();
}

double err_of(int s, int i) { return 1.0 + 0.3 * s + 0.5 * std::sin(i / 30.0); }

TagTable parse(const std::vector<std::pair<std::string, std::string>>& files) {
  TagTable t;
  for (const auto& [name, body] : files) parse_tags(body, name, t);
  return t;
}

// The DataError of parsing body as file "f.csv".
DataError parse_error(const std::string& body) {
  try {
    parse({{"f.csv", body}});
  } catch (const DataError& e) {
    return e;
  }
  ADD_FAILURE() << "no DataError for:\n" << body;
  return DataError("none");
}

std::string t_ns(int frame) { return std::to_string(kT0 + kDt * frame); }

}  // namespace

TEST(MetricsTags, FilesByIndexOrTimeWithOtherColumnsIgnored) {
  const TagTable t = parse({{"i.csv", "tag,index,sequence\nlight,3,a\nlead,4,a\n"},
                            {"scene.csv", "sequence,t_ns,tag,distance_m,kind\r\nb," + t_ns(7) + ",free,12.5,x\r\n"}});
  ASSERT_EQ(t.files, (std::vector<std::string>{"i.csv", "scene.csv"}));
  ASSERT_EQ(t.rows.size(), 3u);
  EXPECT_EQ(t.rows[0].sequence, "a");
  EXPECT_EQ(t.rows[0].index, 3);
  EXPECT_FALSE(t.rows[0].has_t_ns);
  EXPECT_EQ(t.rows[0].tag, "light");
  EXPECT_EQ(t.rows[1].line, 3);
  EXPECT_EQ(t.rows[2].file, 1u);
  EXPECT_EQ(t.rows[2].index, -1);
  EXPECT_TRUE(t.rows[2].has_t_ns);
  EXPECT_EQ(t.rows[2].t_ns, kT0 + kDt * 7);
  EXPECT_EQ(t.rows[2].line, 2);
}

TEST(MetricsTags, MalformedFilesNameTheLine) {
  const auto expect = [](const std::string& body, std::int64_t line, const std::string& what) {
    const DataError e = parse_error(body);
    EXPECT_EQ(e.file(), "f.csv") << body;
    EXPECT_EQ(e.line(), line) << body;
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  };
  expect("sequence,index\na,1\n", 1, "missing column 'tag'");
  expect("index,tag\n1,x\n", 1, "missing column 'sequence'");
  expect("sequence,tag\na,x\n", 1, "missing column 'index' or 't_ns'");
  expect("sequence,tag,index,tag\na,x,1,y\n", 1, "column 'tag' appears twice");
  expect("sequence,tag,index\na,x,1\na,x\n", 3, "expected 3 fields, found 2");
  expect("sequence,tag,index\na,x,1.5\n", 2, "column 'index': expected an integer, got '1.5'");
  expect("sequence,tag,index\na,x,-1\n", 2, "expected a frame number >= 0");
  expect("sequence,tag,t_ns\na,x,12e9\n", 2, "column 't_ns': expected an integer");
  expect("sequence,tag,index\n,x,1\n", 2, "column 'sequence': empty");
  expect("sequence,tag,index\na,,1\n", 2, "column 'tag': '' is not a name");
  expect("sequence,tag,index\na,red light,1\n", 2, "is not a name");
  expect("sequence,tag,index\na,untagged,1\n", 2, "the tag of the frames no row names");
  expect("sequence,tag,index\na,x,1\n\na,y,2\n", 3, "empty line");
  expect("", 0, "empty file");
  EXPECT_EQ(parse({{"f.csv", "sequence,tag,index\na,x,1\n\n"}}).rows.size(), 1u);  // blank lines at the end
}

TEST(MetricsTags, JoinByIndexAndByTimeCountsRowsThatNameNoFrame) {
  const Dataset ds = two_drives();
  const TagTable t =
      parse({{"i.csv", "sequence,index,tag\na,0,light\na,1,light\na,229,lead\na,230,lead\nz,1,free\n"},
             {"t.csv", "sequence,t_ns,tag\nb," + t_ns(5) + ",lead\nb," + std::to_string(kT0 + 1) + ",lead\nb," +
                           t_ns(-1) + ",free\n"},
             {"both.csv", "sequence,index,t_ns,tag\nb,9," + t_ns(9) + ",free\nb,10," + t_ns(11) + ",free\n"}});
  const FrameTags ft = join_tags(t, ds);
  // Matched: a 0, a 1, a 229 by index; b 5 by time; b 9 by both. Not: a 230 (past the end), z
  // (no such sequence), a time between two frames, a time before the first, b 10 at frame 11's time.
  EXPECT_EQ(ft.summary.rows, 10);
  EXPECT_EQ(ft.summary.matched, 5);
  EXPECT_EQ(ft.row_matched, (std::vector<std::uint8_t>{1, 1, 1, 0, 0, 1, 0, 0, 1, 0}));
  EXPECT_EQ(ft.names, (std::vector<std::string>{"free", "lead", "light", "untagged"}));
  const auto name = [&](std::size_t s, std::size_t f) { return ft.names.at(ft.of_frame.at(s).at(f)); };
  EXPECT_EQ(name(0, 0), "light");
  EXPECT_EQ(name(0, 1), "light");
  EXPECT_EQ(name(0, 2), "untagged");
  EXPECT_EQ(name(0, 229), "lead");
  EXPECT_EQ(name(1, 5), "lead");
  EXPECT_EQ(name(1, 9), "free");
  EXPECT_EQ(name(1, 10), "untagged");
  EXPECT_EQ(name(1, 11), "untagged");
  const FrameTags by_env = join_tags(t, ds, true);
  EXPECT_EQ(by_env.names, (std::vector<std::string>{"sunny/free", "sunny/lead", "sunny/light", "sunny/untagged"}));
}

TEST(MetricsTags, AFrameWithTwoTagsIsADataErrorNamingTheLaterRow) {
  const Dataset ds = two_drives();
  // The same tag twice is fine.
  EXPECT_EQ(join_tags(parse({{"f.csv", "sequence,index,tag\na,3,x\na,3,x\n"}}), ds).summary.matched, 2);
  // Index form in one file, time form in another, the same frame.
  const TagTable t = parse({{"i.csv", "sequence,index,tag\na,2,x\na,3,light\n"},
                            {"scene.csv", "sequence,t_ns,tag\na," + t_ns(1) + ",y\na," + t_ns(3) + ",lead\n"}});
  try {
    join_tags(t, ds);
    FAIL() << "no DataError";
  } catch (const DataError& e) {
    EXPECT_EQ(e.file(), "scene.csv");
    EXPECT_EQ(e.line(), 3);
    EXPECT_NE(
        std::string(e.what()).find("frame 3 of sequence 'a' is tagged 'lead' here and 'light' in file 'i.csv' line 3"),
        std::string::npos)
        << e.what();
  }
  // A conflict among rows that name no frame of this dataset is no conflict here.
  EXPECT_EQ(join_tags(parse({{"f.csv", "sequence,index,tag\nq,3,x\nq,3,y\n"}}), ds).summary.matched, 0);
}

TEST(MetricsTags, MetricsPerTagAreTheMeansOverTheTaggedFrames) {
  const Dataset ds = two_drives();
  std::string rows = "sequence,index,tag\n";
  for (int i = 0; i < 60; ++i) rows += "a," + std::to_string(i) + ",light\n";
  std::string scene = "sequence,t_ns,tag,extra\n";
  for (int i = 50; i < 120; ++i) scene += "b," + t_ns(i) + ",lead,1\n";
  for (int i = 200; i < 230; ++i) scene += "b," + t_ns(i) + ",free,1\n";  // frames nobody predicted
  scene += "c," + t_ns(3) + ",free,1\n";
  EvalOptions o;
  o.by = GroupBy::kTag;
  EXPECT_THROW(evaluate(ds, ahead(err_of), o), OptionError);  // by tag needs tags
  o.tags = std::make_shared<const TagTable>(parse({{"i.csv", rows}, {"scene.csv", scene}}));
  const EvalReport r = evaluate(ds, ahead(err_of), o);
  EXPECT_EQ(r.tags.rows, 60 + 70 + 30 + 1);
  EXPECT_EQ(r.tags.matched, 60 + 70 + 30);
  ASSERT_EQ(r.groups.size(), 3u);  // free: tagged frames, none predicted
  const auto mean = [](int s, int from, int to) {
    double sum = 0;
    for (int i = from; i < to; ++i) sum += err_of(s, i);
    return sum / (to - from);
  };
  EXPECT_EQ(r.groups.at("light").scored, 60);
  EXPECT_NEAR(r.groups.at("light").ade, mean(0, 0, 60), 1e-12);
  EXPECT_NEAR(r.groups.at("lead").ade, mean(1, 50, 120), 1e-12);
  EXPECT_NEAR(r.groups.at("lead").fde, mean(1, 50, 120), 1e-12);
  const Metrics& u = r.groups.at("untagged");
  EXPECT_EQ(u.scored, 400 - 60 - 70);
  EXPECT_NEAR(u.ade, (mean(0, 60, 200) * 140 + mean(1, 0, 50) * 50 + mean(1, 120, 200) * 80) / 270, 1e-12);
  EXPECT_NEAR(r.all.ade, (mean(0, 0, 200) + mean(1, 0, 200)) / 2, 1e-12);  // all is untouched
  o.by = GroupBy::kEnv;
  EXPECT_THROW(evaluate(ds, ahead(err_of), o), OptionError);  // tags without by tag
}

TEST(MetricsTags, SummaryOverDatasetsAndTheWarning) {
  const Dataset sunny = two_drives("sunny");
  Dataset other;
  other.sequences.push_back(test::make_sequence("c", "fog", 10, 0.1, test::straight(2.0, 0.0)));
  const TagTable t = parse({{"f.csv", "sequence,index,tag\na,1,x\nc,1,x\nd,1,x\nc,20,x\n"}});
  const TagSummary s = summarize_tags(t, {&sunny, &other});
  EXPECT_EQ(s.rows, 4);
  EXPECT_EQ(s.matched, 2);
  EXPECT_EQ(unmatched_tags_warning(s, "the runs' datasets"),
            "tags: 2 of 4 tagged frames matched a frame of the runs' datasets; the other 2 are ignored (tags of "
            "another dataset, or of frames it does not have?)");
  const TagSummary none = join_tags(parse({{"f.csv", "sequence,index,tag\nd,1,x\n"}}), sunny).summary;
  EXPECT_EQ(
      unmatched_tags_warning(none).find("tags: 0 of 1 tagged frames matched a frame of the dataset; the other 1 is"),
      0u);
  EXPECT_EQ(unmatched_tags_warning(summarize_tags(t, {&sunny, &other, &sunny}), "x").find("2 of 4"), 6u);
  EXPECT_EQ(unmatched_tags_warning(join_tags(parse({{"f.csv", "sequence,index,tag\na,1,x\n"}}), sunny).summary), "");
}

TEST(MetricsTags, CompareByTagPairsTheMethodsPerEnvironmentAndTag) {
  const Dataset ds = two_drives();
  std::string rows = "sequence,index,tag\n";
  for (int i = 0; i < 100; ++i) rows += "a," + std::to_string(i) + ",light\n";
  EvalOptions o;
  o.by = GroupBy::kTag;
  o.tags_by_env = true;
  o.bootstrap = 200;
  o.tags = std::make_shared<const TagTable>(parse({{"t.csv", rows}}));
  ScoredRuns sr;
  sr.opts = o;
  sr.datasets.emplace("d", ds);
  const auto add_run = [&](const std::string& method, double extra) {
    sr.runs.push_back({method, "d", "p.csv", {}});
    sr.seeds.push_back({evaluate(ds, ahead([extra](int s, int i) { return err_of(s, i) + extra; }), o)});
  };
  add_run("ref", 0.0);
  add_run("worse", 0.25);
  const CompareTable t = make_table(sr, TableMetric::kAde, {"sunny"}, "ref");
  EXPECT_EQ(t.domains, (std::vector<std::string>{"sunny/light", "sunny/untagged"}));
  EXPECT_TRUE(t.train_domains.contains("sunny/light"));  // columns of a training environment
  EXPECT_EQ(t.cells.at({"ref", "sunny/light"}).scored, 100);
  for (const char* d : {"sunny/light", "sunny/untagged"}) {
    const DiffCell& diff = t.diffs.at({"worse", d});
    EXPECT_NEAR(diff.value, 0.25, 1e-12) << d;
    EXPECT_NEAR(diff.ci.lo, 0.25, 1e-12) << d;  // the same frames for both: the shared error cancels
    EXPECT_NEAR(diff.ci.hi, 0.25, 1e-12) << d;
  }
  EXPECT_EQ(t.diffs.at({"worse", "sunny/untagged"}).frames, 300);
}
