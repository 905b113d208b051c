// dgsynth's output folder (writers.hpp): image encoding per raw format and generate(), which
// renders and writes a whole raw log atomically and resumably.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>

#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/core/progress.hpp"
#include "dgkit/core/text.hpp"
#include "dgkit/synth/writers.hpp"

namespace fs = std::filesystem;

namespace dgkit::synth {

std::vector<std::uint8_t> encode_image(RawFormat f, const cv::Mat& bgr) {
  if (bgr.type() != CV_8UC3) throw DataError("encode_image: expected an 8-bit BGR image");
  std::vector<std::uint8_t> out;
  if (f == RawFormat::kRobotCar) {
    // GBRG from the top-left pixel: row 0 G B, row 1 R G.
    cv::Mat raw(bgr.rows, bgr.cols, CV_8UC1);
    for (int y = 0; y < bgr.rows; ++y)
      for (int x = 0; x < bgr.cols; ++x) {
        const cv::Vec3b& p = bgr.at<cv::Vec3b>(y, x);
        raw.at<std::uint8_t>(y, x) = (y % 2 == 0) ? (x % 2 == 0 ? p[1] : p[0]) : (x % 2 == 0 ? p[2] : p[1]);
      }
    cv::imencode(".png", raw, out);
  } else {
    cv::imencode(".png", bgr, out);
  }
  return out;
}

namespace {

// Whether out already holds this recipe's output (nothing to do); UsageError when it holds
// another one or anything that is not a dgsynth output.
bool up_to_date(const fs::path& out, const nlohmann::json& recipe) {
  std::error_code ec;
  const fs::path done = out / "synth.json";
  if (!fs::exists(out, ec)) return false;
  if (!fs::exists(done, ec)) throw UsageError("-o " + out.string() + ": exists and is not a dgsynth output");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_file(done));
  } catch (const nlohmann::json::exception& e) {
    throw DataError(done.string(), 0, std::string("not valid JSON: ") + e.what());
  }
  if (j.value("recipe", nlohmann::json()) != recipe)
    throw UsageError("-o " + out.string() +
                     ": holds a dgsynth output made with other options "
                     "(remove it or choose another folder)");
  return true;
}

// Keeps a partial folder of the same recipe (its images are reused), removes one of another
// recipe (an interrupted run: ours to remove), refuses anything else.
void check_partial(const fs::path& partial, const fs::path& recipe_file, const nlohmann::json& recipe) {
  std::error_code ec;
  if (!fs::exists(partial, ec)) return;
  bool same = false;
  if (fs::exists(recipe_file, ec)) {
    try {
      same = nlohmann::json::parse(read_file(recipe_file)) == recipe;
    } catch (const nlohmann::json::exception&) {}
    if (!same) fs::remove_all(partial);  // an interrupted run of other options: ours to remove
  } else {
    throw UsageError(partial.string() + ": exists and is not a dgsynth partial output (remove it)");
  }
}

// Renders and writes every image slot not already in partial; counts them in sum.
void render_images(const Drive& d, const LogOptions& o, const RawLog& log, const fs::path& partial,
                   const ImageFn& render_image, bool progress, GenerateSummary& sum) {
  std::error_code ec;
  Progress bar("dgsynth " + std::string(to_string(o.format)), static_cast<std::int64_t>(log.images.size()), progress);
  std::uint64_t rays = 0;
  double render_s = 0.0;
  for (std::size_t i = 0; i < log.images.size(); ++i) {
    const ImageSlot& slot = log.images[i];
    bool have = true;
    for (const auto& p : slot.paths) have = have && fs::exists(partial / p, ec);
    if (have) {
      ++sum.images_reused;
    } else {
      const auto r0 = std::chrono::steady_clock::now();
      const cv::Mat img = render_image(d.states[slot.state], i, &rays);
      render_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - r0).count();
      if (img.rows != o.camera.height || img.cols != o.camera.width)
        throw DataError("rendered image " + std::to_string(i) + " is " + std::to_string(img.cols) + "x" +
                        std::to_string(img.rows) + ", expected " + std::to_string(o.camera.width) + "x" +
                        std::to_string(o.camera.height));
      const auto bytes = encode_image(o.format, img);
      for (const auto& p : slot.paths) {
        fs::create_directories((partial / p).parent_path());
        write_file_atomic(partial / p, std::span<const std::uint8_t>(bytes));
      }
      ++sum.images_rendered;
      if (render_s > 0) {
        char note[64];
        std::snprintf(note, sizeof note, "%.2f Mrays/s", static_cast<double>(rays) / render_s * 1e-6);
        bar.set_note(note);
      }
    }
    bar.tick();
  }
  bar.finish();
  sum.rays = rays;
}

// synth.json: the recipe and a summary of the log.
std::string summary_json(const Drive& d, const LogOptions& o, const RawLog& log, const nlohmann::json& recipe) {
  nlohmann::ordered_json summary;
  summary["recipe"] = recipe;
  summary["format"] = to_string(o.format);
  summary["inputs"] = log.inputs;
  summary["origin"] = {{"lat", o.frame.origin().lat}, {"lon", o.frame.origin().lon}, {"alt", o.frame.origin().alt}};
  summary["frames"] = o.frames;
  summary["images"] = log.images.size();
  summary["ground_truth_rows"] = log.gt_rows;
  summary["route_legs"] = d.route_legs;
  summary["stops_planned"] = d.stops;
  if (!d.scene.empty())
    summary["traffic"] = {{"lights", d.traffic.lights.size()}, {"vehicles", d.traffic.vehicles.size()}};
  return summary.dump(2) + "\n";
}

}  // namespace

GenerateSummary generate(const Drive& d, const LogOptions& o, const fs::path& out_in, const ImageFn& render_image,
                         const std::string& recipe_json, bool progress) {
  const auto t0 = std::chrono::steady_clock::now();
  fs::path out = out_in;
  if (out.filename().empty()) out = out.parent_path();
  std::error_code ec;
  GenerateSummary sum;
  const nlohmann::json recipe = nlohmann::json::parse(recipe_json);
  if (up_to_date(out, recipe)) {
    sum.up_to_date = true;
    return sum;
  }
  const RawLog log = make_raw_log(d, o);
  fs::path partial = out;
  partial += ".dgkit-partial";
  const fs::path recipe_file = partial / ".dgsynth-recipe.json";
  check_partial(partial, recipe_file, recipe);
  fs::create_directories(partial);
  remove_stale_temporaries(partial);
  write_file_atomic(recipe_file, recipe_json);
  for (const auto& [rel, bytes] : log.files) {
    fs::create_directories((partial / rel).parent_path());
    write_file_atomic(partial / rel, bytes);
  }
  render_images(d, o, log, partial, render_image, progress, sum);
  fs::remove(recipe_file, ec);
  write_file_atomic(partial / "synth.json", summary_json(d, o, log, recipe));
  fs::rename(partial, out, ec);
  if (ec) throw DataError(out.string(), 0, "cannot rename " + partial.string() + " into place: " + ec.message());
  sum.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return sum;
}

}  // namespace dgkit::synth
