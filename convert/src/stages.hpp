#pragma once
// The stages of convert() (internal to convert/src, unit-tested one by one in
// tests/unit/test_convert_stages.cpp). convert() in pipeline.cpp runs them in this order:
//   validate_inputs, choose_origin, interpolate_frames, check_strict, (the output: staging.hpp),
//   prepare_decoding, store_images, stored_camera / check_image_sizes, check_strict again,
//   place_frames, make_manifest.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "dgkit/convert/pipeline.hpp"
#include "dgkit/core/pose.hpp"

namespace dgkit::convert::detail {

class OutputStage;

// --- inputs and origin (frames.cpp) ------------------------------------------------------------

// The options are valid (OptionError naming the field), there is an input (UsageError), every
// sequence's environment label is usable (OptionError "env") and no sequence name is given twice
// (UsageError).
void validate_inputs(const std::vector<SourceSequence>& seqs, const ConvertOptions& opts);

// The dataset origin: the explicit one, else the first reader's hint (a map georeference), else
// the first pose of the first sequence that has poses. DataError naming the first input if none.
GeoPoint choose_origin(const std::vector<SourceSequence>& seqs, const std::optional<GeoPoint>& origin);

// --- interpolation (frames.cpp) ----------------------------------------------------------------

// One frame waiting for its image: the pose is set, the image path and the index are not.
struct Pending {
  std::size_t seq = 0;  // index of its sequence
  Frame frame;
  std::filesystem::path src;      // the source image file
  std::int64_t record = 0;        // the image's source record (for findings)
  std::int64_t video_frame = -1;  // >= 0: src is a video, this its frame (ImageRecord)
};

// A sequence's kept pose records in the dataset frame, in time order.
struct PoseTrack {
  std::vector<std::int64_t> t_ns;
  std::vector<PoseSample> poses;
};
PoseTrack project_poses(const SourceSequence& s, const std::vector<std::size_t>& kept, const LocalFrame& frame);

// How far the poses reach: extrapolated at most tolerance_ns past either end (with their
// velocity), never interpolated across a gap longer than max_gap_ns.
struct PoseReach {
  std::int64_t tolerance_ns = 0, max_gap_ns = 0;
};
PoseReach pose_reach(const ConvertOptions& opts);

// The pose at image time t, or nullopt with a finding ("no_pose", "pose_gap") for the image
// record of sequence.
std::optional<PoseSample> pose_at(const PoseTrack& track, std::int64_t t, const PoseReach& reach,
                                  const std::string& sequence, std::int64_t record, std::vector<QaFinding>& qa);

// A dataset frame at time t from a pose in the frame's axes (attitude as roll/pitch/yaw, speed,
// geodetic position).
Frame frame_from_pose(const PoseSample& ps, std::int64_t t, const LocalFrame& frame);

// The frames of every sequence, in input order, and their sequences (name, env, source set).
struct Frames {
  std::vector<Sequence> sequences;
  std::vector<Pending> pending;
};
// Every sequence: its reader's findings (escaped for terminal and JSON), stream QA of its
// poses and images (check_stream), and a frame at each kept image that a pose reaches.
Frames interpolate_frames(const std::vector<SourceSequence>& seqs, const LocalFrame& frame, const ConvertOptions& opts,
                          std::vector<QaFinding>& qa);

// With opts.strict, any finding is a DataError naming their count and the first.
void check_strict(const ConvertOptions& opts, const std::vector<QaFinding>& qa);

// --- image decoding (images.cpp) ---------------------------------------------------------------

// An undistortion look-up table as OpenCV remap maps (output pixel -> source u, v).
struct Lut {
  cv::Mat map_u, map_v;  // CV_32FC1, native size
};
// Loads a RobotCar-SDK-layout LUT (width*height float64 u values, then as many v values,
// row-major over the output image) of the camera's native size; DataError naming the file.
Lut load_lut(const std::filesystem::path& file, const std::optional<CameraModel>& camera);

// The OpenCV conversion code of a sensor's Bayer pattern read from the top-left pixel ("GBRG",
// "RGGB", "BGGR", "GRBG"), or -1.
int bayer_code(const std::string& pattern);

// Reads and decodes one source image (ImageDecode's steps); empty with err set when it cannot
// be used. native: the size as read.
cv::Mat decode_image(const std::filesystem::path& file, const ImageDecode& d, const Lut* lut, cv::Size& native,
                     std::string& err);

// Each sequence's decoding checked (Bayer pattern, crop: UsageError) and its LUT loaded (copy
// mode only).
std::vector<std::optional<Lut>> prepare_decoding(const std::vector<SourceSequence>& seqs, bool copy);

// What became of each pending frame's image.
struct ImageResults {
  std::vector<char> failed;           // 1: unreadable, the frame is dropped
  std::vector<std::string> fail_msg;  // why
  std::vector<cv::Size> native;       // the size as read (copy mode; empty when not decoded)
  std::int64_t written = 0, reused = 0;
};

// Sets every pending frame's image: in copy mode decoded, resized and written as PNG (in
// parallel, opts.threads), or adopted from the interrupted run being resumed; in reference
// mode the path relative to the sequence's image root.
ImageResults store_images(std::vector<Pending>& pending, const std::vector<SourceSequence>& seqs,
                          const std::vector<std::optional<Lut>>& luts, OutputStage& output, const ConvertOptions& opts,
                          const std::string& source_kind);

// --- video frames (images.cpp, video_frames.cpp) ----------------------------------------------

// Where a pending frame's image is stored in copy mode: images/SEQUENCE/STEM.png, STEM the source
// file's stem, or for a video frame its number with six digits (000042).
std::string stored_image(const Pending& p, const SourceSequence& s);
// The image resized to opts.width x opts.height (area interpolation), PNG-encoded and stored at
// rel (DataError naming src if encoding fails).
void put_resized(const cv::Mat& img, const std::string& rel, const std::filesystem::path& src, OutputStage& output,
                 const ConvertOptions& opts);

// The pending frames that come from videos: one list per video (sequence and file, in the order
// first met), each sorted by frame number. files: the indices of the others (image files).
std::vector<std::vector<std::size_t>> group_video_frames(const std::vector<Pending>& pending,
                                                         std::vector<std::size_t>& files);

struct VideoCounts {
  std::int64_t written = 0, reused = 0;
};
// Stores the frames of one video (indices into pending, sorted by frame number): each frame is
// adopted from the interrupted run being resumed, or decoded (the stream once, in order, skipped
// entirely when every frame is adopted), resized and written in parallel with at most 2 x
// threads decoded frames in memory. A frame the decoder does not reach (the stream ends or a
// packet fails to decode: the numbers after it are no longer certain) is failed in r, with why.
// tick() is called once per frame.
VideoCounts store_video_frames(std::vector<Pending>& pending, const std::vector<std::size_t>& frames,
                               const SourceSequence& s, OutputStage& output, const ConvertOptions& opts, int threads,
                               ImageResults& r, const std::function<void()>& tick);

// An "unreadable_image" finding for each failed image.
void report_unreadable(const std::vector<Pending>& pending, const std::vector<SourceSequence>& seqs,
                       const ImageResults& images, std::vector<QaFinding>& qa);

// --- cameras (images.cpp) ----------------------------------------------------------------------

// The camera model of the stored images: in copy mode the native model cropped as the decoding
// crops and resized to opts.width x opts.height (CameraIntrinsics); in reference mode the
// native model.
CameraModel stored_camera(const CameraModel& native, const ImageDecode& d, const ConvertOptions& opts);

// An "image_size" finding for each decoded image whose size differs from its calibration's.
void check_image_sizes(const std::vector<Pending>& pending, const std::vector<SourceSequence>& seqs,
                       const ImageResults& images, const ConvertOptions& opts, std::vector<QaFinding>& qa);

// --- the dataset (frames.cpp) ------------------------------------------------------------------

// Moves the frames whose image was stored into their sequences (indices 0, 1, ...) and sets
// each sequence's frame count and, in reference mode, its absolute image root.
void place_frames(Frames& frames, const std::vector<char>& failed, const std::vector<SourceSequence>& seqs,
                  const ConvertOptions& opts);

// The manifest of the converted sequences.
Manifest make_manifest(const std::string& source_kind, const ConvertOptions& opts, const GeoPoint& origin,
                       const std::vector<Sequence>& sequences, std::vector<QaFinding> qa, std::string provenance_json);

}  // namespace dgkit::convert::detail
