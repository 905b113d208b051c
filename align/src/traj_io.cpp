// Pose-file and dataset readers of dgkit::align (docs/dgalign.md, "Input formats").
#include <charconv>
#include <cmath>
#include <filesystem>
#include <limits>

#include "dgkit/align/traj.hpp"
#include "dgkit/core/dataset.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/core/pose.hpp"
#include "dgkit/core/text.hpp"

namespace dgkit::align {

namespace fs = std::filesystem;

namespace {

constexpr std::int64_t kNsPerS = 1'000'000'000;

bool is_skipped(std::string_view line) {
  const std::string_view t = text::trim(line);
  return t.empty() || t.front() == '#';
}

double number(std::string_view tok, const char* what, const std::string& file, std::int64_t line) {
  double v = 0.0;
  if (!text::parse_double(tok, v))
    throw DataError(file, line, std::string(what) + ": expected a number, got '" + std::string(tok) + "'");
  if (!std::isfinite(v))
    throw DataError(file, line, std::string(what) + ": expected a finite number, got '" + std::string(tok) + "'");
  return v;
}

void check_increasing(const Trajectory& tr, const std::string& file, std::int64_t line) {
  const auto n = tr.poses.size();
  if (n >= 2 && tr.poses[n - 1].t_ns <= tr.poses[n - 2].t_ns)
    throw DataError(file, line,
                    "time " + text::format_double(static_cast<double>(tr.poses[n - 1].t_ns) * 1e-9) +
                        " s is not after the previous pose's " +
                        text::format_double(static_cast<double>(tr.poses[n - 2].t_ns) * 1e-9) + " s");
}

std::int64_t seconds(std::string_view tok, const std::string& file, std::int64_t line) {
  std::int64_t ns = 0;
  if (!parse_seconds_ns(tok, ns))
    throw DataError(file, line, "timestamp: expected seconds, got '" + std::string(tok) + "'");
  return ns;
}

}  // namespace

bool parse_seconds_ns(std::string_view tok, std::int64_t& ns) {
  // Exact path for [-]digits[.digits] (up to 9 fraction digits used; more are rounded away
  // through the floating-point path).
  std::string_view s = tok;
  const bool neg = !s.empty() && s.front() == '-';
  if (neg) s.remove_prefix(1);
  const auto dot = s.find('.');
  const std::string_view ip = s.substr(0, dot);
  const std::string_view fp = dot == std::string_view::npos ? std::string_view{} : s.substr(dot + 1);
  const auto digits = [](std::string_view d) {
    for (char c : d)
      if (c < '0' || c > '9') return false;
    return true;
  };
  if (!ip.empty() && digits(ip) && digits(fp) && fp.size() <= 9 && ip.size() <= 9 + 9) {
    std::int64_t whole = 0;
    if (std::from_chars(ip.data(), ip.data() + ip.size(), whole).ec == std::errc{} &&
        whole <= std::numeric_limits<std::int64_t>::max() / kNsPerS - 1) {
      std::int64_t frac = 0;
      for (std::size_t i = 0; i < 9; ++i) frac = frac * 10 + (i < fp.size() ? fp[i] - '0' : 0);
      ns = whole * kNsPerS + frac;
      if (neg) ns = -ns;
      return true;
    }
  }
  double v = 0.0;
  if (!text::parse_double(tok, v) || !std::isfinite(v) || std::abs(v) > 9.2e9) return false;
  ns = std::llround(v * 1e9);
  return true;
}

Trajectory parse_tum(std::string_view body, const std::string& file) {
  Trajectory tr;
  tr.source = file;
  text::for_each_line(body, [&](std::int64_t ln, std::string_view line) {
    if (is_skipped(line)) return;
    const auto tok = text::split_ws(line);
    if (tok.size() != 8)
      throw DataError(file, ln, "expected 8 values 't x y z qx qy qz qw' (TUM), got " + std::to_string(tok.size()));
    Pose p;
    p.t_ns = seconds(tok[0], file, ln);
    static const char* names[] = {"t", "x", "y", "z", "qx", "qy", "qz", "qw"};
    double v[8];
    for (int i = 1; i < 8; ++i) v[i] = number(tok[i], names[i], file, ln);
    p.p = {v[1], v[2], v[3]};
    Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    const double norm = q.norm();
    if (std::abs(norm - 1.0) > kQuatNormTolerance)
      throw DataError(file, ln,
                      "quaternion (qx qy qz qw) has norm " + text::format_double(norm) + ", expected 1 (within " +
                          text::format_double(kQuatNormTolerance) + ")");
    p.q = q.normalized();
    tr.poses.push_back(p);
    check_increasing(tr, file, ln);
  });
  if (tr.poses.empty()) throw DataError(file, 0, "no poses");
  return tr;
}

Trajectory parse_kitti(std::string_view poses, const std::string& poses_file, std::string_view times,
                       const std::string& times_file) {
  std::vector<std::int64_t> t;
  std::vector<std::int64_t> t_line;
  text::for_each_line(times, [&](std::int64_t ln, std::string_view line) {
    if (is_skipped(line)) return;
    const std::string_view s = text::trim(line);
    std::int64_t ns = 0;
    if (!text::parse_datetime_ns(s, ns) && !parse_seconds_ns(s, ns))
      throw DataError(times_file, ln,
                      "timestamp: expected seconds or 'YYYY-MM-DD HH:MM:SS.fff', got '" + std::string(s) + "'");
    t.push_back(ns);
    t_line.push_back(ln);
  });
  Trajectory tr;
  tr.source = poses_file;
  std::size_t k = 0;
  text::for_each_line(poses, [&](std::int64_t ln, std::string_view line) {
    if (is_skipped(line)) return;
    const auto tok = text::split_ws(line);
    if (tok.size() != 12)
      throw DataError(poses_file, ln,
                      "expected 12 values (3x4 row-major [R | t], KITTI), got " + std::to_string(tok.size()));
    Eigen::Matrix<double, 3, 4> m;
    for (int i = 0; i < 12; ++i) {
      const std::string what = "value " + std::to_string(i + 1);
      m(i / 4, i % 4) = number(tok[i], what.c_str(), poses_file, ln);
    }
    const Eigen::Matrix3d r = m.leftCols<3>();
    const double ortho = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    if (ortho > kRotationTolerance || r.determinant() < 0.0)
      throw DataError(poses_file, ln,
                      "the 3x3 block is not a rotation (|R^T R - I| max " + text::format_double(ortho) + ", det " +
                          text::format_double(r.determinant()) + ")");
    if (k >= t.size())
      throw DataError(times_file, 0,
                      "has " + std::to_string(t.size()) + " timestamps, fewer than the poses in '" + poses_file + "'");
    Pose p;
    p.t_ns = t[k++];
    p.p = m.col(3);
    p.q = Eigen::Quaterniond(r).normalized();
    tr.poses.push_back(p);
    check_increasing(tr, times_file, t_line[k - 1]);
  });
  if (tr.poses.empty()) throw DataError(poses_file, 0, "no poses");
  if (k != t.size())
    throw DataError(
        times_file, 0,
        "has " + std::to_string(t.size()) + " timestamps but '" + poses_file + "' has " + std::to_string(k) + " poses");
  return tr;
}

Trajectory read_dataset_trajectory(const std::string& spec) {
  std::string dir = spec, seq;
  if (!fs::is_directory(dir)) {
    const auto colon = spec.rfind(':');
    if (colon == std::string::npos || !fs::is_directory(spec.substr(0, colon)))
      throw DataError(spec, 0, "not a dataset folder (DIR or DIR:SEQUENCE)");
    dir = spec.substr(0, colon);
    seq = spec.substr(colon + 1);
  }
  ReadOptions ro;
  ro.verify_checksums = false;  // poses need frames.csv only (its checksum is verified)
  ro.check_images = false;
  const Dataset ds = read_dataset(dir, ro);
  const Sequence* s = nullptr;
  if (seq.empty()) {
    if (ds.sequences.size() != 1) {
      std::string names;
      for (const auto& x : ds.sequences) names += (names.empty() ? "" : ", ") + x.info.name;
      throw DataError(
          dir, 0,
          "has " + std::to_string(ds.sequences.size()) + " sequences; name one as DIR:SEQUENCE (" + names + ")");
    }
    s = &ds.sequences.front();
  } else {
    s = ds.find(seq);
    if (s == nullptr) throw DataError(dir, 0, "has no sequence '" + seq + "'");
  }
  Trajectory tr;
  tr.source = spec;
  for (const Frame& f : s->frames) {
    Pose p;
    p.t_ns = f.t_ns;
    p.p = f.p;
    p.q = quat_from_rpy(f.roll, f.pitch, f.yaw);
    tr.poses.push_back(p);
    if (tr.poses.size() >= 2 && p.t_ns <= tr.poses[tr.poses.size() - 2].t_ns)
      throw DataError(dir, 0,
                      "sequence '" + s->info.name + "': time not increasing at frame " + std::to_string(f.index));
  }
  if (tr.poses.empty()) throw DataError(dir, 0, "sequence '" + s->info.name + "' has no frames");
  return tr;
}

Trajectory read_trajectory(const SourceSpec& spec) {
  const auto colon = spec.path.rfind(':');
  if (fs::is_directory(spec.path) ||
      (colon != std::string::npos && colon > 0 && fs::is_directory(spec.path.substr(0, colon))))
    return read_dataset_trajectory(spec.path);
  const std::string body = read_file(spec.path);
  PoseFormat f = spec.format;
  if (f == PoseFormat::kAuto) {
    std::size_t cols = 0;
    std::int64_t at = 0;
    text::for_each_line(body, [&](std::int64_t ln, std::string_view line) {
      if (cols != 0 || is_skipped(line)) return;
      cols = text::split_ws(line).size();
      at = ln;
    });
    if (cols == 8)
      f = PoseFormat::kTum;
    else if (cols == 12)
      f = PoseFormat::kKitti;
    else if (cols == 0)
      throw DataError(spec.path, 0, "no poses");
    else
      throw DataError(spec.path, at,
                      "cannot tell the format: " + std::to_string(cols) + " values (TUM has 8, KITTI 12)");
  }
  if (f == PoseFormat::kTum) return parse_tum(body, spec.path);
  if (spec.times.empty())
    throw OptionError("times", "''", "'" + spec.path + "' is a KITTI pose file: give its timestamps file");
  return parse_kitti(body, spec.path, read_file(spec.times), spec.times);
}

}  // namespace dgkit::align
