// The stages of convert() one by one (convert/src/stages.hpp, staging.hpp): input validation,
// origin choice, interpolation, --strict, the output staging, image decoding checks, the
// cameras of stored images and the manifest.
#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "stages.hpp"
#include "staging.hpp"
#include "synthetic.hpp"

using namespace dgkit;
using namespace dgkit::convert;
using namespace dgkit::convert::detail;
namespace fs = std::filesystem;

namespace {

constexpr GeoPoint kOrigin{49.0, 8.4, 100.0};

SourceSequence seq(const std::string& name, const std::string& env = "test") {
  SourceSequence s;
  s.name = name;
  s.env = env;
  s.source = "/in/" + name;
  return s;
}

PoseRecord pose(std::int64_t t, const GeoPoint& g = kOrigin) {
  PoseRecord p;
  p.t_ns = t;
  p.geo = g;
  return p;
}

// A track along x at 10 m/s: poses at the given times.
PoseTrack track(const std::vector<std::int64_t>& t) {
  PoseTrack tr;
  for (const std::int64_t ti : t) {
    PoseSample s;
    s.p = {10.0 * static_cast<double>(ti) * 1e-9, 0, 0};
    s.v = {10.0, 0, 0};
    tr.t_ns.push_back(ti);
    tr.poses.push_back(s);
  }
  return tr;
}

std::string usage_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const UsageError& e) {
    return e.what();
  }
  return "(no UsageError)";
}

}  // namespace

TEST(ConvertStages, ValidateInputsNamesFieldsNotFlags) {
  ConvertOptions o;
  EXPECT_NO_THROW(validate_inputs({seq("a"), seq("b")}, o));
  o.width = 4;
  try {
    validate_inputs({seq("a")}, o);
    ADD_FAILURE() << "expected an OptionError";
  } catch (const OptionError& e) {
    EXPECT_EQ(e.field(), "width");
    EXPECT_STREQ(e.what(), "width = 4: expected 8..8192 pixels");
  }
  EXPECT_EQ(usage_error([] { validate_inputs({}, {}); }), "no input given");
  EXPECT_EQ(usage_error([] { validate_inputs({seq("a", "sun ny")}, {}); }),
            "env = 'sun ny': not a valid label ([A-Za-z0-9_.+-])");
  EXPECT_EQ(usage_error([] { validate_inputs({seq("a"), seq("a")}, {}); }), "sequence 'a' is given twice");
}

TEST(ConvertStages, OriginIsExplicitThenHintThenFirstPose) {
  SourceSequence none = seq("none"), posed = seq("posed"), hinted = seq("hinted");
  posed.poses = {pose(5, {1, 2, 3}), pose(6, {4, 5, 6})};
  hinted.origin_hint = GeoPoint{7, 8, 9};
  EXPECT_DOUBLE_EQ(choose_origin({none, posed, hinted}, GeoPoint{10, 11, 12}).lat, 10);
  EXPECT_DOUBLE_EQ(choose_origin({none, posed, hinted}, std::nullopt).lat, 7);
  EXPECT_DOUBLE_EQ(choose_origin({none, posed}, std::nullopt).lat, 1);
  try {
    (void)choose_origin({none}, std::nullopt);
    ADD_FAILURE() << "expected a DataError";
  } catch (const DataError& e) {
    EXPECT_EQ(e.file(), "/in/none");
  }
}

TEST(ConvertStages, PoseAtInterpolatesExtrapolatesAndReportsGaps) {
  const PoseTrack tr = track({0, 100'000'000, 200'000'000, 2'000'000'000});
  const PoseReach reach{20'000'000, 500'000'000};  // 20 ms, 0.5 s
  std::vector<QaFinding> qa;
  EXPECT_DOUBLE_EQ(pose_at(tr, 100'000'000, reach, "s", 1, qa)->p.x(), 1.0);       // a pose's own time
  EXPECT_NEAR(pose_at(tr, 150'000'000, reach, "s", 2, qa)->p.x(), 1.5, 1e-12);     // between two
  EXPECT_NEAR(pose_at(tr, -10'000'000, reach, "s", 3, qa)->p.x(), -0.1, 1e-12);    // 10 ms before
  EXPECT_NEAR(pose_at(tr, 2'015'000'000, reach, "s", 4, qa)->p.x(), 20.15, 1e-9);  // 15 ms after
  EXPECT_TRUE(qa.empty());
  EXPECT_FALSE(pose_at(tr, 2'030'000'000, reach, "s", 5, qa));  // 30 ms after
  EXPECT_FALSE(pose_at(tr, 1'000'000'000, reach, "s", 6, qa));  // in the 1.8 s gap
  EXPECT_FALSE(pose_at({}, 0, reach, "s", 7, qa));
  ASSERT_EQ(qa.size(), 3u);
  EXPECT_EQ(qa[0].kind, "no_pose");
  EXPECT_EQ(qa[0].index, 5);
  EXPECT_EQ(qa[0].detail.rfind("image time 2030000000 ns is 0.03", 0), 0u) << qa[0].detail;
  EXPECT_NE(qa[0].detail.find(" s outside the pose range; frame dropped"), std::string::npos);
  EXPECT_EQ(qa[1].kind, "pose_gap");
  EXPECT_EQ(qa[1].detail, "image time falls in a 1.8 s gap between poses; frame dropped");
  EXPECT_EQ(qa[2].detail, "no pose records; frame dropped");
  const PoseReach r = pose_reach(ConvertOptions{});
  EXPECT_EQ(r.tolerance_ns, 20'000'000);
  EXPECT_EQ(r.max_gap_ns, 500'000'000);
}

TEST(ConvertStages, InterpolateFramesKeepsReachableImagesAndEscapesReaderFindings) {
  const LocalFrame frame(FrameKind::kEnuWgs84, kOrigin);
  SourceSequence s = seq("a");
  s.poses = {pose(0), pose(100'000'000), pose(200'000'000)};
  s.images = {{50'000'000, "a/1.png", 1}, {150'000'000, "a/2.png", 2}, {900'000'000, "a/3.png", 3}};
  s.qa = {{"a", "ins_status", 0, std::string("bad \x1b[31m")}};
  std::vector<QaFinding> qa;
  const Frames f = interpolate_frames({s, seq("b")}, frame, ConvertOptions{}, qa);
  ASSERT_EQ(f.sequences.size(), 2u);
  EXPECT_EQ(f.sequences[1].info.name, "b");
  EXPECT_EQ(f.sequences[0].info.source, "/in/a");
  ASSERT_EQ(f.pending.size(), 2u);  // the image at 0.9 s is past the poses
  EXPECT_EQ(f.pending[1].src, "a/2.png");
  EXPECT_EQ(f.pending[1].frame.t_ns, 150'000'000);
  EXPECT_NEAR(f.pending[1].frame.geo.lat, kOrigin.lat, 1e-12);
  ASSERT_EQ(qa.size(), 2u);
  EXPECT_EQ(qa[0].detail, "bad \\x1b[31m");
  EXPECT_EQ(qa[1].kind, "no_pose");
  EXPECT_EQ(qa[1].index, 3);
}

TEST(ConvertStages, ProjectPosesRotatesIntoTheDatasetFrame) {
  const LocalFrame frame(FrameKind::kEnuWgs84, kOrigin);
  SourceSequence s = seq("a");
  s.poses = {pose(0), pose(10, {49.001, 8.4, 100.0}), pose(20)};
  s.poses[1].v_local = {0, 1, 0};  // north at the second pose
  const PoseTrack t = project_poses(s, {0, 1}, frame);
  ASSERT_EQ(t.t_ns, (std::vector<std::int64_t>{0, 10}));
  EXPECT_LT(t.poses[0].p.norm(), 1e-9);       // the origin
  EXPECT_NEAR(t.poses[1].p.y(), 111.2, 0.1);  // 0.001 deg north
  EXPECT_NEAR(t.poses[1].v.y(), 1.0, 1e-9);   // the same north at 111 m
  EXPECT_NEAR(t.poses[1].v.norm(), 1.0, 1e-12);
}

TEST(ConvertStages, FrameFromPoseSetsAttitudeSpeedAndGeo) {
  const LocalFrame frame(FrameKind::kEnuWgs84, kOrigin);
  PoseSample ps;
  ps.q = quat_from_rpy(0.1, -0.2, 0.3);
  ps.v = {3, 4, 0};
  const Frame f = frame_from_pose(ps, 42, frame);
  EXPECT_EQ(f.t_ns, 42);
  EXPECT_NEAR(f.roll, 0.1, 1e-12);
  EXPECT_NEAR(f.pitch, -0.2, 1e-12);
  EXPECT_NEAR(f.yaw, 0.3, 1e-12);
  EXPECT_DOUBLE_EQ(f.speed, 5.0);
  EXPECT_NEAR(f.geo.alt, kOrigin.alt, 1e-9);
}

TEST(ConvertStages, StrictTurnsAnyFindingIntoOneDataError) {
  ConvertOptions o;
  const std::vector<QaFinding> qa{{"s", "gap", 3, "0.5 s before record 3"}, {"s", "no_pose", 4, "x"}};
  EXPECT_NO_THROW(check_strict(o, qa));
  o.strict = true;
  EXPECT_NO_THROW(check_strict(o, {}));
  try {
    check_strict(o, qa);
    ADD_FAILURE() << "expected a DataError";
  } catch (const DataError& e) {
    EXPECT_STREQ(e.what(), "2 QA finding(s) with strict = true; first: s: gap: 0.5 s before record 3");
  }
}

TEST(ConvertStages, OutputStageResumesRefusesAndStagesReplacements) {
  const fs::path root = test::temp_dir("output-stage");
  const fs::path out = root / "ds";
  const auto commit = [](OutputStage& o, const std::string& recipe) {
    Manifest m;
    m.source_kind = "kitti";
    m.provenance_json = R"({"recipe":")" + recipe + R"("})";
    o.commit(std::move(m), {});
  };
  {
    OutputStage o(out, "r1", false);
    EXPECT_EQ(o.dir(), out);
    EXPECT_FALSE(o.resuming());
    EXPECT_TRUE(fs::exists(out / kJournal));  // a killed run resumes from here
    commit(o, "r1");
  }
  EXPECT_FALSE(fs::exists(out / kJournal));
  EXPECT_TRUE(fs::exists(out / kManifestName));
  {
    OutputStage o(out, "r1", false);  // the same recipe resumes (adopts what is there)
    EXPECT_TRUE(o.resuming());
    commit(o, "r1");
  }
  const std::string refused = usage_error([&] { OutputStage o(out, "r2", false); });
  EXPECT_NE(refused.find("holds a dataset made with different inputs or options"), std::string::npos) << refused;
  EXPECT_EQ(refused.find("--"), std::string::npos) << refused;
  const std::string before = read_file(out / kManifestName);
  {
    OutputStage o(out, "r2", true);  // a replacement is staged, and abandoned here
    EXPECT_EQ(o.dir(), out / kStaging);
    EXPECT_TRUE(fs::exists(out / kStaging / kJournal));
  }
  EXPECT_FALSE(fs::exists(out / kStaging));
  EXPECT_EQ(read_file(out / kManifestName), before);
  {
    OutputStage o(out, "r2", true);
    commit(o, "r2");
  }
  EXPECT_FALSE(fs::exists(out / kStaging));
  EXPECT_NE(read_file(out / kManifestName), before);
  fs::remove_all(root);
}

TEST(ConvertStages, DecodingChecksBayerCropAndLut) {
  SourceSequence s = seq("a");
  EXPECT_EQ(prepare_decoding({s}, true).size(), 1u);
  s.decode.bayer = "GGGG";
  EXPECT_EQ(usage_error([&] { (void)prepare_decoding({s}, true); }),
            "unknown Bayer pattern 'GGGG' (GBRG, RGGB, BGGR or GRBG)");
  s.decode.bayer = "RGGB";
  s.decode.crop_w = 10;  // a width without a height
  EXPECT_EQ(usage_error([&] { (void)prepare_decoding({s}, true); }),
            "sequence 'a': image crop 0,0,10,0: expected X,Y,W,H with X, Y >= 0 and W, H > 0");
  s.decode.crop_w = 0;
  s.decode.lut = "/no/such/lut.bin";
  EXPECT_NO_THROW((void)prepare_decoding({s}, false));         // references: no LUT applied
  EXPECT_THROW((void)prepare_decoding({s}, true), DataError);  // no camera model: no native size
  EXPECT_EQ(bayer_code("GBRG"), cv::COLOR_BayerGR2BGR);
  EXPECT_EQ(bayer_code("gbrg"), -1);
}

TEST(ConvertStages, DecodeImageSaysWhyAnImageIsUnusable) {
  const fs::path root = test::temp_dir("decode-image");
  const fs::path png = root / "a.png";
  cv::imwrite(png.string(), cv::Mat(8, 12, CV_8UC3, cv::Scalar(1, 2, 3)));
  cv::Size native;
  std::string err;
  ImageDecode d;
  EXPECT_EQ(decode_image(png, d, nullptr, native, err).size(), cv::Size(12, 8));
  EXPECT_TRUE(err.empty());
  d.crop_x = 4;
  d.crop_w = 10;
  d.crop_h = 8;
  EXPECT_TRUE(decode_image(png, d, nullptr, native, err).empty());
  EXPECT_EQ(err, png.string() + ": crop 4,0,10,8 does not fit the 12x8 image");
  d.crop_x = 2;
  EXPECT_EQ(decode_image(png, d, nullptr, native, err).size(), cv::Size(10, 8));
  d.bayer = "GBRG";  // a colour file is not a Bayer mosaic
  EXPECT_TRUE(decode_image(png, d, nullptr, native, err).empty());
  EXPECT_EQ(err, png.string() + ": expected a 1-channel GBRG Bayer image, found 3 channels");
  EXPECT_TRUE(decode_image(root / "none.png", {}, nullptr, native, err).empty());
  EXPECT_EQ(err, (root / "none.png").string() + ": not a readable image");
  fs::remove_all(root);
}

// Hand-computed: 40x32, f 100, c (19.5, 15.5); crop 30x20 at (4, 6): c (15.5, 9.5); resized to
// 15x10 (s = 0.5): f 50, c ((15.5 + 0.5) 0.5 - 0.5, (9.5 + 0.5) 0.5 - 0.5) = (7.5, 4.5).
TEST(ConvertStages, StoredCameraFollowsCropAndResize) {
  CameraModel native;
  native.fx = native.fy = 100;
  native.cx = 19.5;
  native.cy = 15.5;
  native.width = 40;
  native.height = 32;
  native.source = "robotcar:x";
  ImageDecode d;
  d.crop_x = 4;
  d.crop_y = 6;
  d.crop_w = 30;
  d.crop_h = 20;
  ConvertOptions o;
  o.width = 15;
  o.height = 10;
  const CameraModel c = stored_camera(native, d, o);
  EXPECT_DOUBLE_EQ(c.fx, 50.0);
  EXPECT_DOUBLE_EQ(c.fy, 50.0);
  EXPECT_DOUBLE_EQ(c.cx, 7.5);
  EXPECT_DOUBLE_EQ(c.cy, 4.5);
  EXPECT_EQ(c.width, 15);
  EXPECT_EQ(c.height, 10);
  EXPECT_EQ(c.source, "robotcar:x");
  o.images = "reference";  // images as recorded: the native model
  EXPECT_DOUBLE_EQ(stored_camera(native, d, o).cx, 19.5);
  EXPECT_EQ(stored_camera(native, d, o).width, 40);
}

TEST(ConvertStages, ImageSizeAndUnreadableFindings) {
  SourceSequence s = seq("a");
  CameraModel cam;
  cam.width = 40;
  cam.height = 32;
  s.camera = cam;
  std::vector<Pending> pending(3);
  for (std::size_t i = 0; i < 3; ++i) {
    pending[i].src = "a/" + std::to_string(i) + ".png";
    pending[i].record = static_cast<std::int64_t>(10 + i);
  }
  ImageResults r;
  r.failed = {0, 0, 1};
  r.fail_msg = {"", "", "a/2.png: not a readable image"};
  r.native = {cv::Size(40, 32), cv::Size(40, 30), cv::Size()};
  std::vector<QaFinding> qa;
  check_image_sizes(pending, {s}, r, ConvertOptions{}, qa);
  report_unreadable(pending, {s}, r, qa);
  ASSERT_EQ(qa.size(), 2u);
  EXPECT_EQ(qa[0].kind, "image_size");
  EXPECT_EQ(qa[0].index, 11);
  EXPECT_EQ(qa[0].detail, "a/1.png is 40x30, calibration says 40x32");
  EXPECT_EQ(qa[1].kind, "unreadable_image");
  EXPECT_EQ(qa[1].detail, "a/2.png: not a readable image; frame dropped");
  ConvertOptions ref;
  ref.images = "reference";
  qa.clear();
  check_image_sizes(pending, {s}, r, ref, qa);
  EXPECT_TRUE(qa.empty());
}

TEST(ConvertStages, PlaceFramesAndManifest) {
  Frames f;
  f.sequences.resize(2);
  f.pending.resize(4);
  f.pending[0].seq = 1;
  f.pending[1].seq = 0;
  f.pending[2].seq = 1;
  f.pending[3].seq = 1;
  for (std::size_t i = 0; i < 4; ++i) f.pending[i].frame.t_ns = static_cast<std::int64_t>(i);
  std::vector<SourceSequence> seqs{seq("a"), seq("b")};
  seqs[0].image_root = "/data/a";
  seqs[1].image_root = "/data/b/../b/images";
  ConvertOptions o;
  o.images = "reference";
  place_frames(f, {0, 0, 1, 0}, seqs, o);
  ASSERT_EQ(f.sequences[1].frames.size(), 2u);  // the failed one is left out
  EXPECT_EQ(f.sequences[1].frames[1].t_ns, 3);
  EXPECT_EQ(f.sequences[1].frames[1].index, 1);
  EXPECT_EQ(f.sequences[1].info.frames, 2);
  EXPECT_EQ(f.sequences[1].info.image_root, "/data/b/images");
  const Manifest m = make_manifest("robotcar", o, kOrigin, f.sequences, {{"b", "gap", 1, "x"}}, "{}");
  EXPECT_EQ(m.source_kind, "robotcar");
  EXPECT_EQ(m.image_mode, "reference");
  EXPECT_EQ(m.image_width, 0);
  EXPECT_EQ(m.sequences.size(), 2u);
  EXPECT_EQ(m.qa.size(), 1u);
  EXPECT_DOUBLE_EQ(m.origin.lat, kOrigin.lat);
  o.images = "copy";
  EXPECT_EQ(make_manifest("robotcar", o, kOrigin, f.sequences, {}, "{}").image_width, 400);
}

TEST(ConvertStages, StoreImagesWritesReferencesOrAdopts) {
  const fs::path root = test::temp_dir("store-images");
  fs::create_directories(root / "raw");
  cv::imwrite((root / "raw" / "000001.png").string(), cv::Mat(16, 32, CV_8UC3, cv::Scalar(10, 20, 30)));
  std::ofstream(root / "raw" / "000002.png") << "not a png";
  SourceSequence s = seq("a");
  s.image_root = root / "raw";
  std::vector<Pending> pending(2);
  pending[0].src = root / "raw" / "000001.png";
  pending[1].src = root / "raw" / "000002.png";
  ConvertOptions o;
  o.width = 16;
  o.height = 8;
  o.threads = 1;
  {
    o.images = "reference";
    OutputStage out(root / "ref", "r", false);
    const ImageResults r = store_images(pending, {s}, {std::nullopt}, out, o, "kitti");
    EXPECT_EQ(pending[1].frame.image, "000002.png");  // relative to the image root, not read
    EXPECT_EQ(r.written, 0);
    EXPECT_EQ(r.failed, (std::vector<char>{0, 0}));
  }
  o.images = "copy";
  for (int run = 0; run < 2; ++run) {  // the second run resumes: the written PNG is adopted
    OutputStage out(root / "copy", "r", false);
    const ImageResults r = store_images(pending, {s}, {std::nullopt}, out, o, "kitti");
    EXPECT_EQ(pending[0].frame.image, "images/a/000001.png");
    EXPECT_EQ(r.written, run == 0 ? 1 : 0);
    EXPECT_EQ(r.reused, run == 0 ? 0 : 1);
    EXPECT_EQ(r.failed, (std::vector<char>{0, 1}));
    EXPECT_EQ(r.fail_msg[1], pending[1].src.string() + ": not a readable image");
    EXPECT_EQ(cv::imread((root / "copy" / "images/a/000001.png").string()).size(), cv::Size(16, 8));
  }
  fs::remove_all(root);
}
