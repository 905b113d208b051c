#include "dgkit/convert/kitti.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/core/pose.hpp"
#include "dgkit/core/text.hpp"

namespace fs = std::filesystem;

namespace dgkit::convert {

namespace {

std::string ten_digits(std::int64_t i) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%010lld", static_cast<long long>(i));
  return buf;
}

}  // namespace

OxtsPacket parse_oxts_line(std::string_view line, const std::string& file, std::int64_t line_no) {
  const auto tok = text::split_ws(line);
  if (tok.size() != kOxtsFields.size())
    throw DataError(file, line_no,
                    "OXTS packet: expected 30 values, found " + std::to_string(tok.size()) +
                        (tok.size() < 30 ? " (truncated?)" : ""));
  OxtsPacket p;
  for (std::size_t i = 0; i < tok.size(); ++i) {
    if (!text::parse_double(tok[i], p.v[i]) || !std::isfinite(p.v[i]))
      throw DataError(file, line_no,
                      "OXTS field " + std::to_string(i + 1) + " '" + kOxtsFields[i] +
                          "': expected a finite number, got '" + std::string(tok[i]) + "'");
  }
  if (std::abs(p.v[0]) > 90.0 || std::abs(p.v[1]) > 180.0)
    throw DataError(file, line_no, "OXTS lat/lon outside WGS84 range (degrees expected)");
  return p;
}

PoseRecord pose_from_oxts(const OxtsPacket& p, std::int64_t t_ns, std::int64_t record) {
  PoseRecord r;
  r.t_ns = t_ns;
  r.record = record;
  r.geo = {p.v[0], p.v[1], p.v[2]};
  r.q_local = quat_from_rpy(p.v[3], p.v[4], p.v[5]);
  r.v_local = {p.v[7], p.v[6], p.v[10]};  // (ve, vn, vu)
  return r;
}

std::vector<std::int64_t> read_kitti_timestamps(const fs::path& file) {
  const std::string body = read_file(file);
  std::vector<std::int64_t> out;
  text::for_each_line(body, [&](std::int64_t n, std::string_view line) {
    line = text::trim(line);
    if (line.empty()) {
      // A trailing empty line is fine; an empty line in between is not.
      return;
    }
    std::int64_t ns;
    if (!text::parse_datetime_ns(line, ns))
      throw DataError(file.string(), n,
                      "expected a timestamp 'YYYY-MM-DD HH:MM:SS.fffffffff', got '" + std::string(line) + "'");
    out.push_back(ns);
  });
  return out;
}

CameraModel read_kitti_camera(const fs::path& calib, int camera) {
  const std::string body = read_file(calib);
  std::map<std::string, std::vector<double>, std::less<>> values;
  const std::string pkey = "P_rect_0" + std::to_string(camera);
  const std::string skey = "S_rect_0" + std::to_string(camera);
  std::int64_t pline = 0, sline = 0;
  text::for_each_line(body, [&](std::int64_t n, std::string_view line) {
    const auto colon = line.find(':');
    if (colon == std::string_view::npos) return;
    const std::string key(text::trim(line.substr(0, colon)));
    if (key != pkey && key != skey) return;
    std::vector<double> v;
    for (auto t : text::split_ws(line.substr(colon + 1))) {
      double d;
      if (!text::parse_double(t, d) || !std::isfinite(d))
        throw DataError(calib.string(), n, key + ": expected numbers, got '" + std::string(t) + "'");
      v.push_back(d);
    }
    (key == pkey ? pline : sline) = n;
    values[key] = std::move(v);
  });
  const auto need = [&](const std::string& key, std::size_t count, std::int64_t line) {
    const auto it = values.find(key);
    if (it == values.end()) throw DataError(calib.string(), 0, "missing '" + key + ":'");
    if (it->second.size() != count)
      throw DataError(
          calib.string(), line,
          key + ": expected " + std::to_string(count) + " values, found " + std::to_string(it->second.size()));
    return it->second;
  };
  const auto P = need(pkey, 12, pline);
  const auto S = need(skey, 2, sline);
  CameraModel c;
  c.fx = P[0];
  c.cx = P[2];
  c.fy = P[5];
  c.cy = P[6];
  c.width = static_cast<int>(std::lround(S[0]));
  c.height = static_cast<int>(std::lround(S[1]));
  c.source = "kitti:" + pkey;
  if (c.fx <= 0 || c.fy <= 0 || c.width <= 0 || c.height <= 0)
    throw DataError(calib.string(), pline, pkey + "/" + skey + ": focal lengths and size must be positive");
  return c;
}

ReaderInfo KittiReader::info() const {
  return {"kitti", "KITTI raw drives (<date>/<date>_drive_NNNN_sync/, OXTS + camera)", "docs/source-kitti.md"};
}

std::string KittiOptions::check() const {
  if (std::find(kKittiCameras.begin(), kKittiCameras.end(), camera) != kKittiCameras.end()) return {};
  std::string names;
  for (std::size_t i = 0; i < kKittiCameras.size(); ++i)
    names += std::string(i == 0 ? "" : i + 1 == kKittiCameras.size() ? " or " : ", ") + std::string(kKittiCameras[i]);
  return "camera = '" + camera + "': expected " + names;
}

namespace {

// The drive's OXTS packets (oxts/data/NNNNNNNNNN.txt, one per stamp of oxts/timestamps.txt) as
// poses; a missing packet file is a "missing_oxts" finding. Returns the number of stamps.
std::size_t read_oxts(const fs::path& oxts, SourceSequence& seq) {
  std::error_code ec;
  const auto oxts_t = read_kitti_timestamps(oxts / "timestamps.txt");
  seq.poses.reserve(oxts_t.size());
  for (std::size_t i = 0; i < oxts_t.size(); ++i) {
    const fs::path f = oxts / "data" / (ten_digits(static_cast<std::int64_t>(i)) + ".txt");
    if (!fs::exists(f, ec)) {
      seq.qa.push_back({seq.name, "missing_oxts", static_cast<std::int64_t>(i), f.string()});
      continue;
    }
    const std::string body = read_file(f);
    std::string_view line(body);
    const auto nl = line.find('\n');
    if (nl != std::string_view::npos && !text::trim(line.substr(nl + 1)).empty())
      throw DataError(f.string(), 2, "expected one OXTS packet per file");
    if (nl != std::string_view::npos) line = line.substr(0, nl);
    const OxtsPacket p = parse_oxts_line(line, f.string(), 1);
    seq.poses.push_back(pose_from_oxts(p, oxts_t[i], static_cast<std::int64_t>(i)));
  }
  return oxts_t.size();
}

// The camera's images (data/NNNNNNNNNN.png, one per stamp of timestamps.txt); a missing one is a
// "missing_image" finding. Returns the number of stamps.
std::size_t read_images(const fs::path& cam, SourceSequence& seq) {
  std::error_code ec;
  const auto img_t = read_kitti_timestamps(cam / "timestamps.txt");
  seq.image_root = fs::absolute(cam / "data");
  for (std::size_t i = 0; i < img_t.size(); ++i) {
    const fs::path f = cam / "data" / (ten_digits(static_cast<std::int64_t>(i)) + ".png");
    if (!fs::exists(f, ec)) {
      seq.qa.push_back({seq.name, "missing_image", static_cast<std::int64_t>(i), f.string()});
      continue;
    }
    seq.images.push_back({img_t[i], f, static_cast<std::int64_t>(i)});
  }
  return img_t.size();
}

}  // namespace

SourceSequence KittiReader::read(const fs::path& drive_in) const {
  std::error_code ec;
  fs::path drive = drive_in;
  if (drive.filename().empty()) drive = drive.parent_path();  // trailing slash
  if (!fs::is_directory(drive, ec)) throw DataError(drive.string(), 0, "KITTI drive folder not found");
  throw_if_invalid(opts_.check());
  SourceSequence seq;
  seq.name = drive.filename().string();
  seq.env = opts_.env;
  seq.source = drive_in.string();
  if (!text::is_safe_name(seq.name))
    throw DataError(drive.string(), 0,
                    "drive folder name is not usable as a sequence name "
                    "([A-Za-z0-9_.+-])");
  const fs::path oxts = drive / "oxts";
  const fs::path cam = drive / opts_.camera;
  for (const fs::path& d : {oxts / "data", cam / "data"})
    if (!fs::is_directory(d, ec)) throw DataError(d.string(), 0, "missing folder (expected a KITTI raw drive layout)");
  const std::size_t oxts_stamps = read_oxts(oxts, seq);
  const std::size_t image_stamps = read_images(cam, seq);
  if (oxts_stamps != image_stamps)
    seq.qa.push_back({seq.name, "count_mismatch", -1,
                      std::to_string(oxts_stamps) + " OXTS stamps vs " + std::to_string(image_stamps) + " " +
                          opts_.camera + " stamps"});

  const int cam_no = opts_.camera.back() - '0';
  const fs::path calib = drive.parent_path() / "calib_cam_to_cam.txt";
  if (fs::exists(calib, ec))
    seq.camera = read_kitti_camera(calib, cam_no);
  else
    seq.qa.push_back({seq.name, "missing_calib", -1, calib.string()});
  return seq;
}

}  // namespace dgkit::convert
