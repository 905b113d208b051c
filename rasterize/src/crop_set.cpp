// dgconvert validate's check of route-map crop sets (crop_set.hpp).
#include "dgkit/rasterize/crop_set.hpp"

#include <algorithm>
#include <map>
#include <sstream>

#include "dgkit/core/checksum.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/core/text.hpp"
#include "dgkit/rasterize/batch.hpp"
#include "dgkit/rasterize/crop_pack.hpp"

namespace dgkit::rasterize {

namespace fs = std::filesystem;

namespace {

// Every record of the pack decompresses and matches its CRC-32; size and SHA-256 as listed.
void check_pack(const Dataset& ds, const std::string& rel, const PackIndex& p, const nlohmann::json& files) {
  const fs::path file = ds.root / rel;
  for (std::size_t i = 0; i < p.records.size(); ++i) (void)read_pack_crop(p, i);
  if (!files.is_object() || !files.contains(rel))
    throw DataError(file.string(), 0, "not listed under \"files\" in routemaps.json");
  const auto& e = files[rel];
  if (e.value("bytes", std::uint64_t{0}) != fs::file_size(file))
    throw DataError(file.string(), 0,
                    "size " + std::to_string(fs::file_size(file)) + " bytes, routemaps.json says " +
                        e.value("bytes", nlohmann::json()).dump());
  const std::string sha = sha256_file(file);
  if (e.value("sha256", std::string()) != sha)
    throw DataError(file.string(), 0,
                    "SHA-256 " + sha + " differs from routemaps.json's " + e.value("sha256", std::string()));
}

CropSetReport validate_set(const Dataset& ds, const fs::path& dir, bool checksums) {
  CropSetReport rep;
  rep.name = dir.filename().string();
  const fs::path meta = dir / "routemaps.json";
  const auto j = fs::exists(meta) ? nlohmann::json::parse(read_file(meta), nullptr, false) : nlohmann::json();
  if (fs::exists(meta) && !j.is_object()) throw DataError(meta.string(), 0, "not a JSON object");
  rep.store = j.is_object() ? j.value("store", std::string("png")) : "png";
  const auto rows = read_crop_index(dir / "index.csv");
  rep.crops = static_cast<std::int64_t>(rows.size());
  std::map<std::string, PackIndex> packs;
  for (const auto& r : rows) {
    const fs::path file = ds.root / r.image;
    if (!fs::exists(file))
      throw DataError((dir / "index.csv").string(), r.line, "crop '" + r.image + "' is listed but missing");
    if (file.extension() != kPackExtension) continue;
    auto it = packs.find(r.image);
    if (it == packs.end()) it = packs.emplace(r.image, read_pack_index(file)).first;
    if (!find_record(it->second, r.index))
      throw DataError(file.string(), 0,
                      "frame " + std::to_string(r.index) + " of sequence " + r.sequence + " (index.csv line " +
                          std::to_string(r.line) + ") is not in this pack");
  }
  rep.packs = static_cast<std::int64_t>(packs.size());
  if (checksums)
    for (const auto& [rel, p] : packs)
      check_pack(ds, rel, p, j.is_object() ? j.value("files", nlohmann::json()) : nlohmann::json());
  return rep;
}

}  // namespace

std::vector<CropIndexRow> read_crop_index(const fs::path& file) {
  std::istringstream in(read_file(file));
  const std::string f = file.string();
  std::vector<CropIndexRow> rows;
  std::string line;
  std::int64_t no = 0;
  int c_seq = -1, c_idx = -1, c_img = -1;
  while (std::getline(in, line)) {
    ++no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const auto cols = text::split(line, ',');
    if (c_seq < 0 && c_idx < 0 && c_img < 0) {  // the header
      for (std::size_t i = 0; i < cols.size(); ++i) {
        if (cols[i] == "sequence") c_seq = int(i);
        if (cols[i] == "index") c_idx = int(i);
        if (cols[i] == "image") c_img = int(i);
      }
      if (c_seq < 0 || c_idx < 0 || c_img < 0) throw DataError(f, no, "expected columns sequence,index,image");
      continue;
    }
    const int need = std::max({c_seq, c_idx, c_img}) + 1;
    if (int(cols.size()) < need)
      throw DataError(f, no, "expected " + std::to_string(need) + " fields, found " + std::to_string(cols.size()));
    CropIndexRow r;
    r.line = no;
    if (!text::parse_int64(cols[c_idx], r.index))
      throw DataError(f, no, "column 'index': expected an integer, got '" + std::string(cols[c_idx]) + "'");
    r.sequence = std::string(cols[c_seq]);
    r.image = std::string(cols[c_img]);
    if (!is_contained_relative_path(r.image)) throw DataError(f, no, "image path '" + r.image + "' leaves the dataset");
    rows.push_back(std::move(r));
  }
  if (c_seq < 0) throw DataError(f, 1, "expected columns sequence,index,image");
  return rows;
}

std::vector<CropSetReport> validate_crop_sets(const Dataset& ds, bool checksums) {
  std::vector<CropSetReport> out;
  const fs::path root = ds.root / kRoutemapsDir;
  if (!fs::is_directory(root)) return out;
  std::vector<fs::path> sets;
  for (const auto& d : fs::directory_iterator(root))
    if (d.is_directory() && fs::exists(d.path() / "index.csv")) sets.push_back(d.path());
  std::sort(sets.begin(), sets.end());
  for (const auto& d : sets) out.push_back(validate_set(ds, d, checksums));
  return out;
}

}  // namespace dgkit::rasterize
