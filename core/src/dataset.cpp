#include "dgkit/core/dataset.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <set>
#include <sstream>
#include <unordered_map>

#include "dgkit/core/checksum.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/core/text.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using nlohmann::ordered_json;

namespace dgkit {

namespace {

constexpr std::size_t kColumns = std::size(kFrameColumns);

std::string header_line() {
  std::string h;
  for (std::size_t i = 0; i < kColumns; ++i) {
    if (i) h += ',';
    h += kFrameColumns[i];
  }
  return h;
}

ordered_json camera_to_json(const CameraModel& c) {
  return ordered_json{{"model", c.model}, {"fx", c.fx},         {"fy", c.fy},
              {"cx", c.cx},       {"cy", c.cy},         {"width", c.width},
              {"height", c.height}, {"source", c.source}};
}

// Typed access to manifest fields; every failure names the JSON path.
struct Field {
  const json& j;
  std::string path;
  const std::string& file;

  [[noreturn]] void fail(const std::string& what) const {
    throw DataError(file, 0, "field '" + path + "': " + what);
  }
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

}  // namespace

const Sequence* Dataset::find(const std::string& name) const {
  for (const auto& s : sequences)
    if (s.info.name == name) return &s;
  return nullptr;
}

fs::path Dataset::image_path(const Sequence& seq, const Frame& f) const {
  if (manifest.image_mode == "reference") return fs::path(seq.info.image_root) / f.image;
  return root / f.image;
}

std::string frames_csv(const std::vector<Sequence>& sequences) {
  std::string out = header_line() + "\n";
  out.reserve(out.size() + 256 * 1024);
  using text::format_double;
  for (const auto& seq : sequences) {
    for (const auto& f : seq.frames) {
      out += seq.info.name;
      out += ',';
      out += std::to_string(f.index);
      out += ',';
      out += std::to_string(f.t_ns);
      for (double v : {f.p.x(), f.p.y(), f.p.z(), f.roll, f.pitch, f.yaw, f.v.x(), f.v.y(),
                       f.v.z(), f.speed, f.geo.lat, f.geo.lon, f.geo.alt}) {
        out += ',';
        out += format_double(v);
      }
      out += ',';
      out += f.image;
      out += ',';
      out += seq.info.env;
      out += '\n';
    }
  }
  return out;
}

std::string manifest_json(const Manifest& m) {
  ordered_json seqs = ordered_json::array();
  for (const auto& s : m.sequences) {
    ordered_json js{{"name", s.name}, {"env", s.env}, {"source", s.source}, {"frames", s.frames},
            {"camera", s.camera ? camera_to_json(*s.camera) : ordered_json(nullptr)}};
    if (!s.image_root.empty()) js["image_root"] = s.image_root;
    seqs.push_back(std::move(js));
  }
  ordered_json findings = ordered_json::array();
  std::map<std::string, std::int64_t> by_kind;
  for (const auto& q : m.qa) {
    findings.push_back(
        {{"sequence", q.sequence}, {"kind", q.kind}, {"index", q.index}, {"detail", q.detail}});
    ++by_kind[q.kind];
  }
  ordered_json files = ordered_json::object();
  for (const auto& [rel, e] : m.files) {
    ordered_json je{{"bytes", e.bytes}};
    if (!e.sha256.empty()) je["sha256"] = e.sha256;
    files[rel] = std::move(je);
  }
  ordered_json provenance = ordered_json::parse(m.provenance_json);
  ordered_json j{
      {"format", "dgkit-dataset"},
      {"format_version", m.format_version},
      {"source_kind", m.source_kind},
      {"frame",
       {{"type", to_string(m.frame)},
        {"origin", {{"lat", m.origin.lat}, {"lon", m.origin.lon}, {"alt", m.origin.alt}}}}},
      {"images", {{"mode", m.image_mode}, {"width", m.image_width}, {"height", m.image_height}}},
      {"sequences", std::move(seqs)},
      {"provenance", std::move(provenance)},
      {"qa", {{"count", m.qa.size()}, {"by_kind", by_kind}, {"findings", std::move(findings)}}},
      {"files", std::move(files)},
  };
  if (!m.pose_sets.empty()) {
    ordered_json sets = ordered_json::array();
    for (const auto& ps : m.pose_sets) {
      ordered_json seqs_j = ordered_json::array();
      for (const auto& s : ps.sequences)
        seqs_j.push_back({{"name", s.name}, {"file", s.file}, {"frames", s.frames}, {"sha256", s.sha256}});
      sets.push_back({{"name", ps.name},
                      {"created_by", ps.created_by},
                      {"sequences", std::move(seqs_j)},
                      {"details", ordered_json::parse(ps.details_json)}});
    }
    j["pose_sets"] = std::move(sets);
  }
  return j.dump(2) + "\n";
}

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
  if (root.at("format").str() != "dgkit-dataset")
    root.at("format").fail("expected \"dgkit-dataset\"");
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
  if (std::abs(m.origin.lat) > 90 || std::abs(m.origin.lon) > 180)
    origin.fail("latitude/longitude out of range");
  const Field images = root.at("images");
  m.image_mode = images.at("mode").str();
  if (m.image_mode != "copy" && m.image_mode != "reference")
    images.at("mode").fail("expected \"copy\" or \"reference\"");
  m.image_width = static_cast<int>(images.at("width").integer());
  m.image_height = static_cast<int>(images.at("height").integer());
  const Field seqs = root.at("sequences");
  if (!seqs.j.is_array()) seqs.fail("expected an array");
  std::set<std::string> names;
  for (std::size_t i = 0; i < seqs.j.size(); ++i) {
    const Field s{seqs.j[i], seqs.path + "[" + std::to_string(i) + "]", file};
    SequenceInfo info;
    info.name = s.at("name").str();
    if (!text::is_safe_name(info.name))
      s.at("name").fail("'" + info.name + "' is not a valid name ([A-Za-z0-9_.+-])");
    if (!names.insert(info.name).second) s.at("name").fail("duplicate sequence '" + info.name + "'");
    info.env = s.at("env").str();
    if (!text::is_safe_name(info.env))
      s.at("env").fail("'" + info.env + "' is not a valid label ([A-Za-z0-9_.+-])");
    info.source = s.at("source").str();
    info.frames = s.at("frames").integer();
    if (info.frames < 0) s.at("frames").fail("negative");
    const Field cam = s.at("camera");
    if (!cam.j.is_null()) info.camera = camera_from(cam);
    if (m.image_mode == "reference") {
      info.image_root = s.at("image_root").str();
      if (!fs::path(info.image_root).is_absolute()) s.at("image_root").fail("expected an absolute path");
    }
    m.sequences.push_back(std::move(info));
  }
  const Field qa = root.at("qa");
  const Field findings = qa.at("findings");
  if (!findings.j.is_array()) findings.fail("expected an array");
  for (std::size_t i = 0; i < findings.j.size(); ++i) {
    const Field f{findings.j[i], findings.path + "[" + std::to_string(i) + "]", file};
    m.qa.push_back({f.at("sequence").str(), f.at("kind").str(), f.at("index").integer(),
                    f.at("detail").str()});
  }
  const Field files = root.at("files");
  if (!files.j.is_object()) files.fail("expected an object");
  for (const auto& [rel, entry] : files.j.items()) {
    const Field e{entry, files.path + "." + rel, file};
    if (!is_contained_relative_path(rel))
      e.fail("path '" + rel + "' must be relative and stay inside the dataset");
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
  m.provenance_json = root.at("provenance").j.dump();
  if (root.has("pose_sets")) {
    const Field sets = root.at("pose_sets");
    if (!sets.j.is_array()) sets.fail("expected an array");
    std::set<std::string> set_names;
    for (std::size_t i = 0; i < sets.j.size(); ++i) {
      const Field f{sets.j[i], sets.path + "[" + std::to_string(i) + "]", file};
      PoseSetInfo ps;
      ps.name = f.at("name").str();
      if (!text::is_safe_name(ps.name))
        f.at("name").fail("'" + ps.name + "' is not a valid name ([A-Za-z0-9_.+-])");
      if (!set_names.insert(ps.name).second) f.at("name").fail("duplicate pose set '" + ps.name + "'");
      ps.created_by = f.at("created_by").str();
      const Field details = f.at("details");
      if (!details.j.is_object()) details.fail("expected an object");
      ps.details_json = details.j.dump();
      const Field sq = f.at("sequences");
      if (!sq.j.is_array()) sq.fail("expected an array");
      if (sq.j.size() != m.sequences.size())
        sq.fail("lists " + std::to_string(sq.j.size()) + " sequences, the dataset has " +
                std::to_string(m.sequences.size()) + " (a pose set covers every sequence)");
      for (std::size_t k = 0; k < sq.j.size(); ++k) {
        const Field e{sq.j[k], sq.path + "[" + std::to_string(k) + "]", file};
        PoseSetSequence pss;
        pss.name = e.at("name").str();
        if (pss.name != m.sequences[k].name)
          e.at("name").fail("expected '" + m.sequences[k].name + "' (the sequences in manifest order), got '" +
                            pss.name + "'");
        pss.file = e.at("file").str();
        if (pss.file != pose_set_file(ps.name, pss.name))
          e.at("file").fail("expected '" + pose_set_file(ps.name, pss.name) + "', got '" + pss.file + "'");
        pss.frames = e.at("frames").integer();
        if (pss.frames != m.sequences[k].frames)
          e.at("frames").fail(std::to_string(pss.frames) + " rows, the sequence has " +
                              std::to_string(m.sequences[k].frames) + " frames");
        pss.sha256 = e.at("sha256").str();
        const auto it = m.files.find(pss.file);
        if (it == m.files.end()) e.at("file").fail("'" + pss.file + "' is not listed in files");
        if (it->second.sha256 != pss.sha256)
          e.at("sha256").fail("differs from the digest of '" + pss.file + "' in files");
        ps.sequences.push_back(std::move(pss));
      }
      m.pose_sets.push_back(std::move(ps));
    }
  }
  return m;
}

Dataset read_dataset(const fs::path& root, const ReadOptions& opts) {
  std::error_code ec;
  if (!fs::is_directory(root, ec))
    throw DataError(root.string(), 0, "not a folder (expected a dgkit dataset)");
  Dataset ds;
  ds.root = root;
  const fs::path manifest_path = root / kManifestName;
  if (!fs::exists(manifest_path, ec))
    throw DataError(manifest_path.string(), 0,
                    "missing: not a dgkit dataset (or an interrupted conversion; re-run it)");
  ds.manifest = parse_manifest(read_file(manifest_path), manifest_path.string());
  const Manifest& m = ds.manifest;

  // Listed files: present, sizes and digests as recorded, no symlink escaping the dataset.
  const fs::path canon_root = fs::weakly_canonical(root, ec);
  for (const auto& [rel, e] : m.files) {
    const fs::path p = root / rel;
    const std::string ctx = manifest_path.string();
    if (!fs::is_regular_file(p, ec))
      throw DataError(ctx, 0, "listed file '" + rel + "' is missing or not a regular file");
    const fs::path canon = fs::weakly_canonical(p, ec);
    const auto [a, b] = std::mismatch(canon_root.begin(), canon_root.end(), canon.begin(), canon.end());
    if (a != canon_root.end())
      throw DataError(ctx, 0, "listed file '" + rel + "' resolves outside the dataset");
    const auto size = fs::file_size(p, ec);
    if (size != e.bytes)
      throw DataError(ctx, 0, "listed file '" + rel + "' has " + std::to_string(size) +
                                  " bytes, manifest says " + std::to_string(e.bytes));
    const bool verify = opts.verify_checksums || rel == kFramesName;  // frames.csv always
    if (verify && !e.sha256.empty() && sha256_file(p) != e.sha256)
      throw DataError(ctx, 0, "checksum mismatch for '" + rel + "' (file changed or corrupt)");
  }
  if (!m.files.contains(kFramesName))
    throw DataError(manifest_path.string(), 0, "files does not list frames.csv");

  // frames.csv
  const fs::path frames_path = root / kFramesName;
  const std::string fp = frames_path.string();
  const std::string body = read_file(frames_path);
  std::unordered_map<std::string, std::size_t> seq_index;
  for (std::size_t i = 0; i < m.sequences.size(); ++i) {
    seq_index.emplace(m.sequences[i].name, i);
    ds.sequences.push_back({m.sequences[i], {}});
  }
  std::size_t pos = 0;
  std::int64_t line_no = 0;
  std::size_t current = SIZE_MAX;
  std::vector<bool> seen(m.sequences.size(), false);
  const std::string header = header_line();
  while (pos < body.size()) {
    std::size_t end = body.find('\n', pos);
    if (end == std::string::npos) end = body.size();
    std::string_view line(body.data() + pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line_no == 1) {
      if (line != header)
        throw DataError(fp, 1, "unexpected header; expected '" + header + "'");
      continue;
    }
    if (line.empty()) throw DataError(fp, line_no, "empty line");
    const auto cols = text::split(line, ',');
    if (cols.size() != kColumns)
      throw DataError(fp, line_no, "expected " + std::to_string(kColumns) + " fields, found " +
                                       std::to_string(cols.size()));
    const std::string name(cols[0]);
    const auto it = seq_index.find(name);
    if (it == seq_index.end())
      throw DataError(fp, line_no, "sequence '" + name + "' is not listed in dataset.json");
    if (it->second != current) {
      if (seen[it->second])
        throw DataError(fp, line_no, "rows of sequence '" + name + "' are not contiguous");
      seen[it->second] = true;
      current = it->second;
    }
    Sequence& seq = ds.sequences[current];
    Frame f;
    if (!text::parse_int64(cols[1], f.index))
      throw DataError(fp, line_no, "column 'index': expected an integer, got '" + std::string(cols[1]) + "'");
    if (f.index != static_cast<std::int64_t>(seq.frames.size()))
      throw DataError(fp, line_no, "column 'index': expected " + std::to_string(seq.frames.size()) +
                                       " (contiguous from 0), got " + std::to_string(f.index));
    if (!text::parse_int64(cols[2], f.t_ns))
      throw DataError(fp, line_no, "column 't_ns': expected an integer (nanoseconds), got '" +
                                       std::string(cols[2]) + "'");
    if (!seq.frames.empty() && f.t_ns <= seq.frames.back().t_ns)
      throw DataError(fp, line_no, "column 't_ns': time does not increase within sequence '" +
                                       name + "'");
    double v[13];
    for (int k = 0; k < 13; ++k) {
      if (!text::parse_double(cols[3 + k], v[k]) || !std::isfinite(v[k]))
        throw DataError(fp, line_no, std::string("column '") + kFrameColumns[3 + k] +
                                         "': expected a finite number, got '" +
                                         std::string(cols[3 + k]) + "'");
    }
    f.p = {v[0], v[1], v[2]};
    f.roll = v[3];
    f.pitch = v[4];
    f.yaw = v[5];
    f.v = {v[6], v[7], v[8]};
    f.speed = v[9];
    f.geo = {v[10], v[11], v[12]};
    constexpr double kPi = std::numbers::pi + 1e-9;
    for (int k = 3; k < 6; ++k)
      if (std::abs(v[k]) > kPi)
        throw DataError(fp, line_no, std::string("column '") + kFrameColumns[3 + k] +
                                         "': angle outside [-pi, pi] (radians expected)");
    if (f.speed < 0) throw DataError(fp, line_no, "column 'speed': negative");
    if (std::abs(f.geo.lat) > 90 || std::abs(f.geo.lon) > 180)
      throw DataError(fp, line_no, "columns 'lat'/'lon': outside WGS84 range (degrees expected)");
    f.image = std::string(cols[16]);
    if (!is_contained_relative_path(f.image))
      throw DataError(fp, line_no, "column 'image': '" + f.image +
                                       "' must be a relative path that stays inside its root");
    if (m.image_mode == "copy" && !m.files.contains(f.image))
      throw DataError(fp, line_no, "column 'image': '" + f.image + "' is not listed in dataset.json");
    if (m.image_mode == "reference" && opts.check_images &&
        !fs::is_regular_file(fs::path(seq.info.image_root) / f.image, ec))
      throw DataError(fp, line_no, "column 'image': referenced image '" +
                                       (fs::path(seq.info.image_root) / f.image).string() +
                                       "' does not exist");
    if (cols[17] != seq.info.env)
      throw DataError(fp, line_no, "column 'env': '" + std::string(cols[17]) +
                                       "' differs from the sequence's label '" + seq.info.env + "'");
    seq.frames.push_back(std::move(f));
  }
  if (line_no == 0) throw DataError(fp, 0, "empty file (expected a header line)");
  for (const auto& seq : ds.sequences)
    if (static_cast<std::int64_t>(seq.frames.size()) != seq.info.frames)
      throw DataError(fp, 0, "sequence '" + seq.info.name + "' has " +
                                 std::to_string(seq.frames.size()) + " rows, dataset.json says " +
                                 std::to_string(seq.info.frames));
  if (opts.check_pose_sets)
    for (const auto& ps : m.pose_sets) (void)read_pose_set(ds, ps.name);
  return ds;
}

DatasetWriter::DatasetWriter(fs::path root) : root_(std::move(root)) {
  std::error_code ec;
  fs::create_directories(root_, ec);
  if (ec) throw DataError(root_.string(), 0, "cannot create output folder: " + ec.message());
  remove_stale_temporaries(root_);
}

void DatasetWriter::put_file(const std::string& rel, std::span<const std::uint8_t> bytes) {
  if (!is_contained_relative_path(rel))
    throw std::invalid_argument("DatasetWriter: path escapes the dataset: " + rel);
  const fs::path p = root_ / rel;
  std::error_code ec;
  fs::create_directories(p.parent_path(), ec);
  if (ec) throw DataError(p.parent_path().string(), 0, "cannot create folder: " + ec.message());
  write_file_atomic(p, bytes);
  FileEntry e{sha256_hex(bytes), bytes.size()};
  std::lock_guard lock(mutex_);
  files_[rel] = std::move(e);
}

bool DatasetWriter::adopt_existing(const std::string& rel) {
  const fs::path p = root_ / rel;
  std::error_code ec;
  if (!is_contained_relative_path(rel) || !fs::is_regular_file(p, ec)) return false;
  FileEntry e{sha256_file(p), fs::file_size(p, ec)};
  std::lock_guard lock(mutex_);
  files_[rel] = std::move(e);
  return true;
}

void DatasetWriter::commit(Manifest manifest, const std::vector<Sequence>& sequences) {
  const std::string csv = frames_csv(sequences);
  put_file(kFramesName, std::span<const std::uint8_t>(
                            reinterpret_cast<const std::uint8_t*>(csv.data()), csv.size()));
  {
    std::lock_guard lock(mutex_);
    for (const auto& [k, v] : files_) manifest.files[k] = v;
  }
  write_file_atomic(root_ / kManifestName, manifest_json(manifest));
}

}  // namespace dgkit
