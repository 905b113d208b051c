#pragma once
// Raw-format writers of dgsynth: a true drive (drive.hpp) logged as a KITTI raw drive, an
// Oxford RobotCar run or a CARLA log, in exactly the layouts dgconvert reads
// (docs/source-kitti.md, docs/source-robotcar.md, docs/source-carla.md), with each format's
// sensor noise, and the true trajectory beside it (ground_truth.csv, docs/dgsynth.md).
//
// make_raw_log() is pure (every file's bytes and the list of image slots); generate() writes
// it into a temporary folder, renders the images through a callback, and renames the folder.
#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>

#include "dgkit/core/geodesy.hpp"
#include "dgkit/synth/drive.hpp"
#include "dgkit/synth/render.hpp"

namespace dgkit::synth {

enum class RawFormat { kKitti, kRobotCar, kCarla };
std::string_view to_string(RawFormat f);
// robotcar -> RobotCar run, kitti -> KITTI raw drive, any other style (CARLA weathers) -> CARLA.
RawFormat format_for_style(std::string_view style);

// Sensor noise of the logs (the truth is noise-free). Position noise is per ENU axis: white
// noise per packet plus a first-order Gauss-Markov bias (stationary std pos_bias_m, time
// constant pos_bias_tau_s; vertical twice the horizontal), as a GNSS/INS solution drifts.
struct NoiseOptions {
  bool enabled = true;  // --noise on|off
  // GNSS/INS: KITTI OXTS packets, RobotCar gps/ins.csv.
  double pos_white_m = 0.01;
  double pos_bias_m = 0.03;
  double pos_bias_tau_s = 30.0;
  double att_white_rad = 0.0003;  // roll, pitch, yaw, each packet
  double yaw_bias_rad = 0.001;    // constant heading bias of the run (std)
  double vel_white_mps = 0.02;    // each axis
  // Visual odometry: RobotCar vo/vo.csv, each frame-to-frame motion.
  double vo_scale_sigma = 0.01;      // relative error of the step length
  double vo_trans_sigma_m = 0.002;   // each axis
  double vo_rot_sigma_rad = 0.0005;  // each axis
  // CARLA logs are the simulator's own state: no noise.
  std::string check() const;
};

struct LogOptions {
  RawFormat format = RawFormat::kKitti;
  std::int64_t frames = 0;                     // camera frames
  double rate_hz = 10.0;                       // camera (and CARLA tick) rate; step_hz / rate_hz integral
  double ins_rate_hz = 50.0;                   // RobotCar INS rate; KITTI OXTS runs at the camera rate
  std::int64_t start_ns = -1;                  // log clock at drive time 0 (UTC ns); -1: the format's default
  std::string name;                            // KITTI drive number "0001", RobotCar run folder (default:
                                               // the start time), CARLA route folder; empty: default
  std::string weather;                         // CARLA: the weather (style) name recorded in the log
  std::string map_name = "dgsynth";            // CARLA recorder map name (/Game/Carla/Maps/<map_name>)
  LocalFrame frame{FrameKind::kEnuWgs84, {}};  // the world's ENU frame (ground truth frame)
  CameraModel camera;                          // the rendered images' intrinsics and size
  // RobotCar: the INS pose in the vehicle frame (SDK ins.txt, SDK axes x fwd, y right, z down).
  Eigen::Matrix4d robotcar_G_vehicle_ins = Eigen::Matrix4d::Identity();
  NoiseOptions noise;
  std::uint64_t seed = 1;
  std::string check(const Drive& drive) const;
};

// One image to render: the drive state it shows and the files it is written to.
struct ImageSlot {
  std::size_t state = 0;           // index into Drive::states
  std::int64_t t_ns = 0;           // log clock
  std::vector<std::string> paths;  // relative to the output folder
};

struct RawLog {
  std::vector<std::pair<std::string, std::string>> files;  // relative path -> bytes
  std::vector<ImageSlot> images;
  std::vector<std::string> inputs;  // what to pass to dgconvert (relative paths)
  std::int64_t gt_rows = 0;
};

// Every log file (calibration, pose streams, timestamps, ground truth) and the image slots.
RawLog make_raw_log(const Drive& drive, const LogOptions& opts);

// The image file bytes for a rendered BGR image: PNG (colour; RobotCar: a single-channel
// GBRG Bayer mosaic, as the stereo camera records it).
std::vector<std::uint8_t> encode_image(RawFormat f, const cv::Mat& bgr);

// Renders the image of one slot (BGR 8-bit, opts.camera size); adds the rays cast to *rays.
using ImageFn = std::function<cv::Mat(const VehicleState& state, std::size_t slot, std::uint64_t* rays)>;

struct GenerateSummary {
  bool up_to_date = false;  // out already held this recipe: nothing written
  std::int64_t images_rendered = 0, images_reused = 0;
  std::uint64_t rays = 0;
  double seconds = 0.0;
  // What reading the map found (map::load_map's warnings) and why its cache was not used.
  std::vector<std::string> map_warnings;
  std::string map_cache_note;
};

// Writes the log into out: files go into "<out>.dgkit-partial" (the recipe first, images as
// they are rendered, each atomically), which is renamed to out at the end, with synth.json
// (recipe_json and a summary) last inside it. A re-run with the same recipe resumes a partial
// folder (reusing its images) or, when out is complete, does nothing. out holding a different
// recipe, or anything that is not a dgsynth output, is a UsageError.
GenerateSummary generate(const Drive& drive, const LogOptions& opts, const std::filesystem::path& out,
                         const ImageFn& render_image, const std::string& recipe_json, bool progress);

}  // namespace dgkit::synth
