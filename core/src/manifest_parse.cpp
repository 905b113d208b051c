// dataset.json to a Manifest: every field typed and checked, every failure naming the file and
// the JSON path (docs/format.md).
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>

#include "dgkit/core/dataset.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/core/geodesy.hpp"
#include "dgkit/core/text.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace dgkit {

namespace {

// Typed access to manifest fields; every failure names the JSON path.
struct Field {
  const json& j;
  std::string path;
  const std::string& file;

  [[noreturn]] void fail(const std::string& what) const { throw DataError(file, 0, "field '" + path + "': " + what); }
  Field at(const std::string& key) const {
    if (!j.is_object()) fail("expected an object");
    const auto it = j.find(key);
    if (it == j.end()) throw DataError(file, 0, "missing field '" + path + "." + key + "'");
    return Field{*it, path + "." + key, file};
  }
  bool has(const std::string& key) const { return j.is_object() && j.contains(key); }
  std::string str() const {
    if (!j.is_string()) fail("expected a string");
    return j.get<std::string>();
  }
  double num() const {
    if (!j.is_number()) fail("expected a number");
    const double v = j.get<double>();
    if (!std::isfinite(v)) fail("expected a finite number");
    return v;
  }
  std::int64_t integer() const {
    if (!j.is_number_integer()) fail("expected an integer");
    return j.get<std::int64_t>();
  }
};

CameraModel camera_from(const Field& f) {
  CameraModel c;
  c.model = f.at("model").str();
  if (c.model != "pinhole") f.at("model").fail("expected \"pinhole\", got \"" + c.model + "\"");
  c.fx = f.at("fx").num();
  c.fy = f.at("fy").num();
  c.cx = f.at("cx").num();
  c.cy = f.at("cy").num();
  c.width = static_cast<int>(f.at("width").integer());
  c.height = static_cast<int>(f.at("height").integer());
  c.source = f.at("source").str();
  if (c.fx <= 0 || c.fy <= 0) f.fail("focal lengths must be positive");
  if (c.width <= 0 || c.height <= 0) f.fail("image size must be positive");
  return c;
}

Field element(const Field& array, std::size_t i) {
  return Field{array.j[i], array.path + "[" + std::to_string(i) + "]", array.file};
}

Field array_at(const Field& parent, const std::string& key) {
  const Field f = parent.at(key);
  if (!f.j.is_array()) f.fail("expected an array");
  return f;
}

// format, format_version, source_kind, frame, images.
void parse_header(const Field& root, Manifest& m) {
  if (root.at("format").str() != "dgkit-dataset") root.at("format").fail("expected \"dgkit-dataset\"");
  m.format_version = static_cast<int>(root.at("format_version").integer());
  if (m.format_version != kFormatVersion)
    root.at("format_version")
        .fail("unsupported version " + std::to_string(m.format_version) + ", this dgkit reads " +
              std::to_string(kFormatVersion));
  m.source_kind = root.at("source_kind").str();
  const Field frame = root.at("frame");
  if (!kFrameKindNames.parse(frame.at("type").str(), m.frame))
    frame.at("type").fail("expected \"enu\" or \"kitti-mercator\"");
  const Field origin = frame.at("origin");
  m.origin = {origin.at("lat").num(), origin.at("lon").num(), origin.at("alt").num()};
  if (std::abs(m.origin.lat) > 90 || std::abs(m.origin.lon) > 180) origin.fail("latitude/longitude out of range");
  const Field images = root.at("images");
  m.image_mode = images.at("mode").str();
  if (m.image_mode != "copy" && m.image_mode != "reference")
    images.at("mode").fail("expected \"copy\" or \"reference\"");
  m.image_width = static_cast<int>(images.at("width").integer());
  m.image_height = static_cast<int>(images.at("height").integer());
}

SequenceInfo parse_sequence(const Field& s, const std::string& image_mode) {
  SequenceInfo info;
  info.name = s.at("name").str();
  if (!text::is_safe_name(info.name)) s.at("name").fail("'" + info.name + "' is not a valid name ([A-Za-z0-9_.+-])");
  info.env = s.at("env").str();
  if (!text::is_safe_name(info.env)) s.at("env").fail("'" + info.env + "' is not a valid label ([A-Za-z0-9_.+-])");
  info.source = s.at("source").str();
  info.frames = s.at("frames").integer();
  if (info.frames < 0) s.at("frames").fail("negative");
  const Field cam = s.at("camera");
  if (!cam.j.is_null()) info.camera = camera_from(cam);
  if (image_mode == "reference") {
    info.image_root = s.at("image_root").str();
    if (!fs::path(info.image_root).is_absolute()) s.at("image_root").fail("expected an absolute path");
  }
  return info;
}

void parse_sequences(const Field& root, Manifest& m) {
  const Field seqs = array_at(root, "sequences");
  std::set<std::string> names;
  for (std::size_t i = 0; i < seqs.j.size(); ++i) {
    const Field s = element(seqs, i);
    SequenceInfo info = parse_sequence(s, m.image_mode);
    if (!names.insert(info.name).second) s.at("name").fail("duplicate sequence '" + info.name + "'");
    m.sequences.push_back(std::move(info));
  }
}

void parse_qa(const Field& root, Manifest& m) {
  const Field findings = array_at(root.at("qa"), "findings");
  for (std::size_t i = 0; i < findings.j.size(); ++i) {
    const Field f = element(findings, i);
    m.qa.push_back({f.at("sequence").str(), f.at("kind").str(), f.at("index").integer(), f.at("detail").str()});
  }
}

void parse_files(const Field& root, Manifest& m) {
  const Field files = root.at("files");
  if (!files.j.is_object()) files.fail("expected an object");
  for (const auto& [rel, entry] : files.j.items()) {
    const Field e{entry, files.path + "." + rel, files.file};
    if (!is_contained_relative_path(rel)) e.fail("path '" + rel + "' must be relative and stay inside the dataset");
    FileEntry fe;
    const std::int64_t bytes = e.at("bytes").integer();
    if (bytes < 0) e.at("bytes").fail("negative");
    fe.bytes = static_cast<std::uintmax_t>(bytes);
    if (e.has("sha256")) {
      fe.sha256 = e.at("sha256").str();
      if (fe.sha256.size() != 64) e.at("sha256").fail("expected 64 hex digits");
    }
    m.files.emplace(rel, std::move(fe));
  }
}

// One sequence entry of a pose set: its file named by the rule, its rows and digest as listed.
PoseSetSequence parse_pose_set_sequence(const Field& e, const std::string& set, const SequenceInfo& seq,
                                        const Manifest& m) {
  PoseSetSequence pss;
  pss.name = e.at("name").str();
  if (pss.name != seq.name)
    e.at("name").fail("expected '" + seq.name + "' (the sequences in manifest order), got '" + pss.name + "'");
  pss.file = e.at("file").str();
  if (pss.file != pose_set_file(set, pss.name))
    e.at("file").fail("expected '" + pose_set_file(set, pss.name) + "', got '" + pss.file + "'");
  pss.frames = e.at("frames").integer();
  if (pss.frames != seq.frames)
    e.at("frames").fail(std::to_string(pss.frames) + " rows, the sequence has " + std::to_string(seq.frames) +
                        " frames");
  pss.sha256 = e.at("sha256").str();
  const auto it = m.files.find(pss.file);
  if (it == m.files.end()) e.at("file").fail("'" + pss.file + "' is not listed in files");
  if (it->second.sha256 != pss.sha256) e.at("sha256").fail("differs from the digest of '" + pss.file + "' in files");
  return pss;
}

PoseSetInfo parse_pose_set(const Field& f, const Manifest& m) {
  PoseSetInfo ps;
  ps.name = f.at("name").str();
  if (!text::is_safe_name(ps.name)) f.at("name").fail("'" + ps.name + "' is not a valid name ([A-Za-z0-9_.+-])");
  ps.created_by = f.at("created_by").str();
  const Field details = f.at("details");
  if (!details.j.is_object()) details.fail("expected an object");
  ps.details_json = details.j.dump();
  const Field sq = array_at(f, "sequences");
  if (sq.j.size() != m.sequences.size())
    sq.fail("lists " + std::to_string(sq.j.size()) + " sequences, the dataset has " +
            std::to_string(m.sequences.size()) + " (a pose set covers every sequence)");
  for (std::size_t k = 0; k < sq.j.size(); ++k)
    ps.sequences.push_back(parse_pose_set_sequence(element(sq, k), ps.name, m.sequences[k], m));
  return ps;
}

void parse_pose_sets(const Field& root, Manifest& m) {
  if (!root.has("pose_sets")) return;
  const Field sets = array_at(root, "pose_sets");
  std::set<std::string> names;
  for (std::size_t i = 0; i < sets.j.size(); ++i) {
    const Field f = element(sets, i);
    PoseSetInfo ps = parse_pose_set(f, m);
    if (!names.insert(ps.name).second) f.at("name").fail("duplicate pose set '" + ps.name + "'");
    m.pose_sets.push_back(std::move(ps));
  }
}

}  // namespace

Manifest parse_manifest(const std::string& text_in, const std::string& file) {
  json j;
  try {
    j = json::parse(text_in);
  } catch (const json::exception& e) {  // parse_error, or out_of_range for a number like 1e999
    throw DataError(file, 0, std::string("not valid JSON: ") + e.what());
  }
  const Field root{j, "$", file};
  if (!j.is_object()) root.fail("expected a JSON object");
  Manifest m;
  parse_header(root, m);
  parse_sequences(root, m);
  parse_qa(root, m);
  parse_files(root, m);
  m.provenance_json = root.at("provenance").j.dump();
  parse_pose_sets(root, m);
  return m;
}

}  // namespace dgkit
