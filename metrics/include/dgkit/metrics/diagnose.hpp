#pragma once
// Domain-shift diagnostics (docs/dgeval.md, "diagnose"): per environment, the distributions a
// cross-domain error gap can be tied to — speed, curvature of the ground-truth future, turn
// classes, image brightness and contrast, route-map occupancy.
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "dgkit/core/dataset.hpp"
#include "dgkit/core/enum_table.hpp"
#include "dgkit/core/future.hpp"

namespace dgkit::metrics {

struct DiagnoseOptions {
  FutureOptions future;                           // the ground-truth future (curvature, turn class)
  double turn_threshold_rad = kTurnThresholdRad;  // as dgeval --by turn (--turn-deg 15)
  int image_every = 10;                           // images and crops of every N-th frame of a sequence
  double speed_bin = 1.0;                         // histogram bin width (m/s)
  double curvature_bin = 0.01;                    // histogram bin width (1/m)
  double min_path_m = 1.0;                        // shorter futures have no curvature (standing still)
  std::string routemaps = "default";              // route-map set (DATASET/routemaps/<name>/index.csv)
  // "" when valid, else "field = value: rule" (the future's own check as core words it).
  std::string check() const;
};

// A sample's distribution: mean, percentiles (linear interpolation between order statistics,
// NumPy's default) and a histogram with bins [k·bin, (k+1)·bin), k = 0.. (values < 0 go to 0).
struct Distribution {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  std::int64_t n = 0;
  double mean = kNaN, p5 = kNaN, p50 = kNaN, p95 = kNaN;
  double bin = 1.0;
  std::vector<std::int64_t> hist;
};
Distribution describe(std::vector<double> values, double bin);

struct DomainDiagnostics {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  std::string env;
  std::int64_t sequences = 0, frames = 0;
  Distribution speed;                         // frames' speed (m/s)
  Distribution curvature;                     // |heading change| / path length of the GT future (1/m)
  std::int64_t curvature_skipped = 0;         // frames with no valid future or a short path
  std::map<std::string, std::int64_t> turns;  // left, right, straight, unknown
  // Images of sampled frames, grey levels g in [0, 1] (OpenCV BGR -> grey):
  std::int64_t images = 0;
  double brightness_mean = kNaN;  // mean over images of mean(g)
  double brightness_std = kNaN;   // standard deviation over images of mean(g)
  double contrast_mean = kNaN;    // mean over images of the RMS contrast std(g)
  // Route-map crops of sampled frames (R channel = drivable road coverage):
  std::int64_t crops = 0;        // 0 when the dataset has no such set
  double occupancy_mean = kNaN;  // mean over crops of the fraction of road (mean R / 255)
};

struct Diagnostics {
  std::vector<std::string> datasets;
  DiagnoseOptions options;
  std::vector<DomainDiagnostics> domains;  // sorted by env
};

// Share of the domain's frames in a turn class (a kTurnClasses name); 0 without frames.
double turn_share(const DomainDiagnostics& d, const std::string& turn_class);

// Reads every sampled image and crop; throws OptionError for invalid options, DataError naming
// a file that cannot be read.
Diagnostics diagnose(const std::vector<const Dataset*>& datasets, const DiagnoseOptions& opts);

// Curvature of one future: |yaw at the last valid point| / polyline length from the ego origin
// through the valid points up to it; NaN when no point is valid or the path is shorter than
// min_path_m.
double future_curvature(const std::vector<FuturePoint>& future, double min_path_m);

// The formats of dgeval diagnose (csv: one row per domain, histograms left out).
enum class DiagnosticsFormat { kText, kJson, kCsv };
inline constexpr auto kDiagnosticsFormats = make_enum_table<DiagnosticsFormat>(
    {{DiagnosticsFormat::kText, "text"}, {DiagnosticsFormat::kJson, "json"}, {DiagnosticsFormat::kCsv, "csv"}});
std::string render_diagnostics(const Diagnostics& d, DiagnosticsFormat format);
// The report's <table class="diagnostics" id="diagnostics"> element.
std::string render_diagnostics_html(const Diagnostics& d);
// format: a kDiagnosticsFormats name or html; OptionError "format = NAME: ..." otherwise.
std::string render_diagnostics(const Diagnostics& d, const std::string& format);

}  // namespace dgkit::metrics
