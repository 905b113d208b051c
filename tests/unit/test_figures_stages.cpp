// The stages of the figures: chart ranges and bar positions, the overlay's geometry and chart
// (metrics/src/plot_stages.hpp), the overlay's inputs (figures_stages.hpp) and the diagnostics'
// sampling and statistics (diagnose_stages.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "diagnose_stages.hpp"
#include "dgkit/core/error.hpp"
#include "figures_stages.hpp"
#include "plot_stages.hpp"
#include "synthetic.hpp"

using namespace dgkit;
using namespace dgkit::metrics;
namespace fs = std::filesystem;

TEST(PlotStages, RangeCoversPointsAndErrorBars) {
  plot::Chart c;
  c.series.push_back({"a", {1, 2, NAN}, {2, 4, 100}, {1.5, NAN, NAN}, {2.5, 5, NAN}});
  const plot::detail::Range r = plot::detail::range_of(c);
  EXPECT_DOUBLE_EQ(r.x0, 0.98);  // 2 % of the x span each side
  EXPECT_DOUBLE_EQ(r.x1, 2.02);
  EXPECT_DOUBLE_EQ(r.y0, 0.0);               // y from zero
  EXPECT_DOUBLE_EQ(r.y1, 5.0 + 0.03 * 3.5);  // 3 % of the data's y span above
  c.y_from_zero = false;
  EXPECT_DOUBLE_EQ(plot::detail::range_of(c).y0, 1.5);
  plot::Chart bars;
  bars.bars = true;
  bars.categories = {"x", "y", "z"};
  const plot::detail::Range b = plot::detail::range_of(bars);
  EXPECT_DOUBLE_EQ(b.x0, -0.5);
  EXPECT_DOUBLE_EQ(b.x1, 2.5);
  EXPECT_DOUBLE_EQ(b.y1, 1.03);  // no data: 0..1
}

TEST(PlotStages, BarsOfASeriesSitInsideTheirCategory) {
  plot::Chart c;
  c.bars = true;
  c.categories = {"x", "y"};
  c.series.resize(2);
  const plot::Layout L = plot::layout(c, 900, 540);
  const double group = L.px(0.8) - L.px(0);
  EXPECT_NEAR(plot::detail::series_px(c, L, 0, 1) - L.px(1), -group / 4, 1e-9);
  EXPECT_NEAR(plot::detail::series_px(c, L, 1, 1) - L.px(1), group / 4, 1e-9);
  c.bars = false;
  EXPECT_DOUBLE_EQ(plot::detail::series_px(c, L, 1, 0.5), L.px(0.5));
}

TEST(PlotStages, OverlaySizeAndTopDownChart) {
  plot::Overlay o;
  o.panel_height = 300;
  plot::detail::OverlaySize s = plot::detail::overlay_size(o);
  EXPECT_DOUBLE_EQ(s.camera_w, 400);  // 4:3 placeholder
  EXPECT_EQ(s.width, 400 + 480 + 10);
  EXPECT_EQ(s.height, 326);
  o.title = "t";
  o.crop.width = 200;
  o.crop.height = 100;
  s = plot::detail::overlay_size(o);
  EXPECT_DOUBLE_EQ(s.crop_w, 600);
  EXPECT_EQ(s.width, 400 + 600 + 480 + 20);
  EXPECT_EQ(s.height, 356);

  const plot::Chart c = plot::detail::top_down_chart({{"gt", {1, 2}, {0, 0.5}, 7, false}});
  ASSERT_EQ(c.series.size(), 1u);
  EXPECT_EQ(c.series[0].x, (std::vector<double>{0, 1, 2}));  // from the ego origin
  EXPECT_EQ(c.series[0].y, (std::vector<double>{0, 0, 0.5}));
  EXPECT_EQ(c.series[0].colour, 7);
  EXPECT_TRUE(c.equal_aspect);
  EXPECT_FALSE(c.y_from_zero);
}

TEST(OverlayStages, FrameLookupNamesTheRequestField) {
  Dataset ds;
  ds.root = "data/k";
  ds.sequences.push_back(test::make_sequence("s", "e", 5, 0.1, test::straight(1, 0)));
  EXPECT_EQ(&detail::overlay_sequence(ds, "s", 4), &ds.sequences[0]);
  try {
    detail::overlay_sequence(ds, "s", 5);
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_EQ(e.field(), "index");
    EXPECT_EQ(std::string(e.what()), "index = 5: not a frame of sequence 's' (5 frames)");
  }
  try {
    detail::overlay_sequence(ds, "t", 0);
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_EQ(std::string(e.what()), "sequence = t: not in data/k");
  }
}

TEST(OverlayStages, CropGeometryAndIndex) {
  const fs::path dir = test::temp_dir("geom");
  std::ofstream(dir / "good.json") << R"({"crop": {"resolution_m_per_px": 0.25, "ego_u": 0.5, "ego_v": 0.75}})";
  std::ofstream(dir / "none.json") << "{}";
  std::ofstream(dir / "text.json") << R"({"crop": {"resolution_m_per_px": "x", "ego_u": 0.5, "ego_v": 0.75}})";
  std::ofstream(dir / "zero.json") << R"({"crop": {"resolution_m_per_px": 0, "ego_u": 0.5, "ego_v": 0.75}})";
  const plot::CropGeometry g = detail::read_crop_geometry(dir / "good.json");
  EXPECT_DOUBLE_EQ(g.resolution_m_per_px, 0.25);
  EXPECT_DOUBLE_EQ(g.ego_v, 0.75);
  for (const char* bad : {"none.json", "text.json", "zero.json"})
    EXPECT_THROW(detail::read_crop_geometry(dir / bad), DataError) << bad;
  fs::remove_all(dir);

  const std::string index = "sequence,index,image\ns,3,a.png\nbroken row\ns,4,b.png\nt,4,c.png\n";
  EXPECT_EQ(detail::find_crop(index, "s", 4), "b.png");
  EXPECT_EQ(detail::find_crop(index, "t", 4), "c.png");
  EXPECT_EQ(detail::find_crop(index, "s", 5), "");
  EXPECT_EQ(detail::find_crop("s,4,x.png\n", "s", 4), "");  // line 1 is the header
}

TEST(OverlayStages, TrajectoriesOfTheTruthAndOfEachMode) {
  const Sequence seq = test::make_sequence("s", "e", 40, 0.1, test::straight(2, 0));
  std::string csv;
  const plot::Trajectory g = detail::ground_truth_trajectory(seq, 30, {}, csv);
  EXPECT_EQ(g.colour, 7);
  EXPECT_EQ(g.x.size(), 4u);  // 0.9 s of future left: 0.1875 .. 0.75
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "ground_truth,0,1,0.1875,0.375,0");

  Predictions p;
  p.file = "p.csv";
  p.samples = {{"s", 1, 0, 0.25, {{1, 2, 0, 0}}},
               {"s", 1, 1, 0.75, {{1, 3, 1, 0}, {2, 4, 1, 0}}},
               {"s", 2, 0, 1, {{1, 9, 9, 0}}}};
  csv.clear();
  const auto t = detail::method_trajectories("M", p, 2, "s", 1, csv);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t[0].label, "M mode 0");
  EXPECT_TRUE(t[0].dashed);   // less probable
  EXPECT_FALSE(t[1].dashed);  // the most probable mode
  EXPECT_EQ(t[1].colour, 2);
  EXPECT_EQ(csv, "M,0,0.25,1,2,0\nM,1,0.75,1,3,1\nM,1,0.75,2,4,1\n");
  csv.clear();
  EXPECT_EQ(detail::method_trajectories("M", p, 0, "s", 2, csv)[0].label, "M");  // one mode: no suffix
  EXPECT_THROW(detail::method_trajectories("M", p, 0, "s", 3, csv), DataError);
}

TEST(DiagnoseStages, CropIndexIsStrict) {
  Dataset ds;
  ds.root = test::temp_dir("cropidx");
  fs::create_directories(ds.root / "routemaps/default");
  const auto write = [&](const std::string& body) { std::ofstream(ds.root / "routemaps/default/index.csv") << body; };
  EXPECT_TRUE(detail::read_crop_index(ds, "default").empty());  // no set
  write("sequence,index,image\ns,3,routemaps/default/a.png\n\ns,5,routemaps/default/b.png\n");
  const detail::CropIndex idx = detail::read_crop_index(ds, "default");
  EXPECT_EQ(idx.at("s").at(5), "routemaps/default/b.png");
  EXPECT_TRUE(detail::read_crop_index(ds, "").empty());
  for (const char* bad : {"seq,index,image\n", "sequence,index,image\ns,3\n", "sequence,index,image\ns,x,a.png\n",
                          "sequence,index,image\ns,3,../a.png\n"}) {
    write(bad);
    EXPECT_THROW(detail::read_crop_index(ds, "default"), DataError) << bad;
  }
  fs::remove_all(ds.root);
}

TEST(DiagnoseStages, SampleSequenceAndSummarize) {
  Dataset ds;
  ds.root = test::temp_dir("diagseq");
  Sequence seq = test::make_sequence("s", "road", 10, 0.1, test::straight(3, 0));
  for (auto& f : seq.frames) f.image.clear();
  seq.frames[0].image = "img.png";
  cv::imwrite((ds.root / "img.png").string(), cv::Mat(2, 2, CV_8UC3, cv::Scalar(51, 51, 51)));  // grey 0.2
  ds.sequences.push_back(seq);
  DiagnoseOptions o;
  o.image_every = 5;
  detail::DomainSamples a;
  EXPECT_EQ(a.turns.size(), 4u);
  detail::sample_sequence(ds, ds.sequences[0], {}, o, a);
  EXPECT_EQ(a.frames, 10);
  EXPECT_EQ(a.speed.size(), 10u);
  EXPECT_EQ(a.brightness.size(), 1u);  // frames 0 and 5 sampled, only 0 has an image
  EXPECT_DOUBLE_EQ(a.brightness[0], 0.2);
  EXPECT_DOUBLE_EQ(a.contrast[0], 0.0);
  EXPECT_EQ(a.turns.at("straight") + a.turns.at("unknown"), 10);
  const DomainDiagnostics d = detail::summarize("road", a, o);
  EXPECT_EQ(d.env, "road");
  EXPECT_EQ(d.sequences, 1);
  EXPECT_EQ(d.images, 1);
  EXPECT_DOUBLE_EQ(d.brightness_mean, 0.2);
  EXPECT_DOUBLE_EQ(d.brightness_std, 0.0);
  EXPECT_EQ(d.crops, 0);
  EXPECT_TRUE(std::isnan(d.occupancy_mean));
  EXPECT_DOUBLE_EQ(d.speed.mean, 3.0);
  detail::CropIndex crops{{"s", {{0, "img.png"}}}};  // frame 5 has none
  EXPECT_THROW(detail::sample_sequence(ds, ds.sequences[0], crops, o, a), DataError);
  fs::remove_all(ds.root);
}

TEST(DiagnoseStages, GreyLevelsAndRoadOccupancy) {
  const fs::path dir = test::temp_dir("levels");
  cv::Mat half(2, 4, CV_8UC3, cv::Scalar(0, 0, 0));
  half(cv::Rect(0, 0, 2, 2)).setTo(cv::Scalar(0, 0, 255));  // left half red: road
  cv::imwrite((dir / "crop.png").string(), half);
  EXPECT_DOUBLE_EQ(detail::road_occupancy(dir / "crop.png"), 0.5);
  cv::Mat grey(2, 2, CV_8UC1, cv::Scalar(0));
  grey.at<std::uint8_t>(0, 0) = grey.at<std::uint8_t>(0, 1) = 255;  // half white: mean 0.5, RMS contrast 0.5
  cv::imwrite((dir / "grey.png").string(), grey);
  const detail::GreyLevels g = detail::grey_levels(dir / "grey.png");
  EXPECT_DOUBLE_EQ(g.mean, 0.5);
  EXPECT_DOUBLE_EQ(g.contrast, 0.5);
  EXPECT_THROW(detail::grey_levels(dir / "none.png"), DataError);
  fs::remove_all(dir);
}

TEST(DiagnoseStages, OptionChecksNameTheField) {
  DiagnoseOptions o;
  EXPECT_EQ(o.check(), "");
  o.speed_bin = 0;
  EXPECT_EQ(o.check(), "speed_bin = 0: expected a positive width (m/s)");
  o = {};
  o.routemaps = "../x";
  EXPECT_EQ(o.check(), "routemaps = ../x: expected a set name");
  o = {};
  o.min_path_m = -1;
  EXPECT_EQ(o.check(), "min_path_m = -1: expected a distance >= 0 (m)");
  EXPECT_THROW(diagnose({}, o), OptionError);
}
