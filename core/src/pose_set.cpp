// Pose sets of a dataset (dataset.hpp, docs/format.md#pose-sets): reading, applying and adding
// DATASET/poses/<set>/<sequence>.csv.
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <set>
#include <sstream>
#include <unordered_map>

#include "dgkit/core/checksum.hpp"
#include "dgkit/core/dataset.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/core/text.hpp"
#include "pose_columns.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using nlohmann::ordered_json;

namespace dgkit {

const PoseSetInfo* Manifest::find_pose_set(const std::string& name) const {
  for (const auto& p : pose_sets)
    if (p.name == name) return &p;
  return nullptr;
}

std::string pose_set_file(const std::string& set, const std::string& sequence) {
  return std::string(kPosesDir) + "/" + set + "/" + sequence + ".csv";
}

std::string pose_set_csv(const Sequence& seq) {
  std::string out;
  for (std::size_t i = 0; i < std::size(kPoseColumns); ++i) {
    if (i) out += ',';
    out += kPoseColumns[i];
  }
  out += '\n';
  using text::format_double;
  for (const auto& f : seq.frames) {
    out += std::to_string(f.index);
    out += ',';
    out += std::to_string(f.t_ns);
    for (double v : {f.p.x(), f.p.y(), f.p.z(), f.roll, f.pitch, f.yaw, f.v.x(), f.v.y(), f.v.z(), f.speed, f.geo.lat,
                     f.geo.lon, f.geo.alt}) {
      out += ',';
      out += format_double(v);
    }
    out += '\n';
  }
  return out;
}

namespace {

// Replaces the pose fields of seq's frames with those of a pose set file's body.
void parse_pose_set_file(const std::string& body, const std::string& fp, Sequence& seq) {
  constexpr std::size_t kCols = std::size(kPoseColumns);
  std::string header;
  for (std::size_t i = 0; i < kCols; ++i) header += (i ? "," : "") + std::string(kPoseColumns[i]);
  std::int64_t rows = 0;
  text::for_each_line(body, [&](std::int64_t line_no, std::string_view line) {
    if (line_no == 1) {
      if (line != header) throw DataError(fp, 1, "unexpected header; expected '" + header + "'");
      return;
    }
    if (line.empty()) throw DataError(fp, line_no, "empty line");
    const auto cols = text::split(line, ',');
    if (cols.size() != kCols)
      throw DataError(fp, line_no,
                      "expected " + std::to_string(kCols) + " fields, found " + std::to_string(cols.size()));
    std::int64_t index = 0, t_ns = 0;
    if (!text::parse_int64(cols[0], index))
      throw DataError(fp, line_no, "column 'index': expected an integer, got '" + std::string(cols[0]) + "'");
    if (index != rows)
      throw DataError(
          fp, line_no,
          "column 'index': expected " + std::to_string(rows) + " (contiguous from 0), got " + std::to_string(index));
    if (rows >= static_cast<std::int64_t>(seq.frames.size()))
      throw DataError(
          fp, line_no,
          "more rows than the " + std::to_string(seq.frames.size()) + " frames of sequence '" + seq.info.name + "'");
    Frame& f = seq.frames[static_cast<std::size_t>(rows)];
    if (!text::parse_int64(cols[1], t_ns))
      throw DataError(fp, line_no,
                      "column 't_ns': expected an integer (nanoseconds), got '" + std::string(cols[1]) + "'");
    if (t_ns != f.t_ns)
      throw DataError(fp, line_no,
                      "column 't_ns': " + std::to_string(t_ns) + " differs from frame " + std::to_string(index) +
                          "'s time " + std::to_string(f.t_ns) + " in frames.csv");
    detail::parse_pose_columns(cols, 2, kPoseColumns, fp, line_no, f);
    ++rows;
  });
  if (rows == 0 && body.empty()) throw DataError(fp, 0, "empty file (expected a header line)");
  if (rows != static_cast<std::int64_t>(seq.frames.size()))
    throw DataError(fp, 0,
                    std::to_string(rows) + " rows, sequence '" + seq.info.name + "' has " +
                        std::to_string(seq.frames.size()) + " frames");
}

}  // namespace

std::vector<Sequence> read_pose_set(const Dataset& ds, const std::string& name) {
  const PoseSetInfo* ps = ds.manifest.find_pose_set(name);
  if (!ps) {
    std::string have;
    for (const auto& p : ds.manifest.pose_sets) have += (have.empty() ? "" : ", ") + p.name;
    throw DataError((ds.root / kManifestName).string(), 0,
                    "no pose set '" + name + "' (the dataset has " + (have.empty() ? "none" : have) + ")");
  }
  std::vector<Sequence> out = ds.sequences;
  for (std::size_t k = 0; k < out.size(); ++k) {
    const PoseSetSequence& e = ps->sequences[k];
    const fs::path p = ds.root / e.file;
    const std::string body = read_file(p);
    const auto bytes = std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(body.data()), body.size());
    if (sha256_hex(bytes) != e.sha256)
      throw DataError((ds.root / kManifestName).string(), 0,
                      "checksum mismatch for '" + e.file + "' (file changed or corrupt)");
    parse_pose_set_file(body, p.string(), out[k]);
  }
  return out;
}

Dataset apply_pose_set(Dataset ds, const std::string& name) {
  ds.sequences = read_pose_set(ds, name);
  return ds;
}

void add_pose_set(const fs::path& root, const std::string& name, const std::string& created_by,
                  const std::string& details_json, const std::vector<Sequence>& poses) {
  if (!text::is_safe_name(name)) throw UsageError("pose set name '" + name + "' is not valid ([A-Za-z0-9_.+-]{1,128})");
  ReadOptions ro;
  ro.verify_checksums = false;
  ro.check_images = false;
  const Dataset ds = read_dataset(root, ro);
  if (ds.manifest.find_pose_set(name))
    throw UsageError("the dataset '" + root.string() + "' already has a pose set '" + name +
                     "' (pose sets are never overwritten: choose another name)");
  if (poses.size() != ds.sequences.size())
    throw DataError(root.string(), 0,
                    "pose set '" + name + "' has " + std::to_string(poses.size()) + " sequences, the dataset " +
                        std::to_string(ds.sequences.size()));
  Manifest m = ds.manifest;
  PoseSetInfo ps;
  ps.name = name;
  ps.created_by = created_by;
  ps.details_json = ordered_json::parse(details_json).dump();
  for (std::size_t k = 0; k < poses.size(); ++k) {
    const Sequence& a = ds.sequences[k];
    const Sequence& b = poses[k];
    if (b.info.name != a.info.name || b.frames.size() != a.frames.size())
      throw DataError(root.string(), 0,
                      "pose set '" + name + "': sequence " + std::to_string(k) + " is '" + b.info.name + "' with " +
                          std::to_string(b.frames.size()) + " frames, expected '" + a.info.name + "' with " +
                          std::to_string(a.frames.size()));
    for (std::size_t i = 0; i < a.frames.size(); ++i)
      if (a.frames[i].index != b.frames[i].index || a.frames[i].t_ns != b.frames[i].t_ns)
        throw DataError(root.string(), 0,
                        "pose set '" + name + "': frame " + std::to_string(i) + " of '" + a.info.name +
                            "' has another index or time than frames.csv");
    const std::string csv = pose_set_csv(b);
    const auto bytes = std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(csv.data()), csv.size());
    const std::string rel = pose_set_file(name, b.info.name);
    const fs::path p = root / rel;
    std::error_code ec;
    fs::create_directories(p.parent_path(), ec);
    if (ec) throw DataError(p.parent_path().string(), 0, "cannot create folder: " + ec.message());
    write_file_atomic(p, bytes);
    FileEntry fe{sha256_hex(bytes), bytes.size()};
    ps.sequences.push_back({b.info.name, rel, static_cast<std::int64_t>(b.frames.size()), fe.sha256});
    m.files[rel] = std::move(fe);
  }
  m.pose_sets.push_back(std::move(ps));
  write_file_atomic(root / kManifestName, manifest_json(m));
}

}  // namespace dgkit
