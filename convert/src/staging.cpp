#include "staging.hpp"

#include "dgkit/core/checksum.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace dgkit::convert::detail {

namespace {

std::string recipe_in(const fs::path& file) {
  try {
    const json j = json::parse(read_file(file));
    if (j.contains("provenance")) return j["provenance"].value("recipe", "");
    return j.value("recipe", "");
  } catch (const std::exception&) {
    return {};
  }
}

}  // namespace

std::string recipe_of(const json& provenance, const std::vector<SourceSequence>& seqs, const std::string& kind) {
  json r{{"source_kind", kind}, {"options", provenance.value("options", json::object())}};
  json inputs = json::array();
  for (const auto& s : seqs) inputs.push_back(fs::absolute(s.source).lexically_normal().string());
  r["inputs"] = std::move(inputs);
  const std::string d = r.dump();
  return sha256_hex({reinterpret_cast<const std::uint8_t*>(d.data()), d.size()});
}

// Overwriting a complete dataset converts into this folder inside the output and swaps the
// result into place at the end, so a failure (a full disk) or a kill leaves the old dataset.

// Moves a completed staged conversion (its dataset.json written) over the old dataset. Each step
// can be redone: a kill in between is finished by the next run (prepare_output).
void finish_staged(const fs::path& out) {
  const fs::path st = out / kStaging;
  std::error_code ec;
  fs::remove(st / kJournal, ec);
  fs::remove(out / kManifestName, ec);  // first: never a manifest over a mix of old and new
  if (fs::exists(st / kImagesDir, ec)) {
    fs::remove_all(out / kImagesDir, ec);
    fs::rename(st / kImagesDir, out / kImagesDir);
  }
  if (fs::exists(st / kFramesName, ec)) fs::rename(st / kFramesName, out / kFramesName);
  fs::rename(st / kManifestName, out / kManifestName);
  fs::remove_all(st, ec);
  if (fs::is_empty(out / kImagesDir, ec)) fs::remove(out / kImagesDir, ec);  // images by reference
}

OutputPlan prepare_output(const fs::path& out, const std::string& recipe, bool overwrite) {
  std::error_code ec;
  if (!fs::exists(out, ec)) return {out, false};
  if (!fs::is_directory(out, ec)) throw UsageError("output '" + out.string() + "' exists and is not a folder");
  if (fs::is_empty(out, ec)) return {out, false};
  const fs::path staging = out / kStaging;
  if (fs::exists(staging, ec)) {
    if (fs::exists(staging / kManifestName, ec)) {
      finish_staged(out);  // a kill during the swap
    } else if (recipe_in(staging / kJournal) == recipe && overwrite) {
      return {staging, true};
    } else {
      fs::remove_all(staging, ec);  // never a dataset: an abandoned replacement
    }
  }
  const fs::path manifest = out / kManifestName;
  const fs::path journal = out / kJournal;
  const bool has_manifest = fs::exists(manifest, ec);
  const bool has_journal = fs::exists(journal, ec);
  if (!has_manifest && !has_journal)
    throw UsageError("output folder '" + out.string() +
                     "' is not empty and holds no dgkit dataset; choose an empty or new folder");
  const std::string existing = has_journal ? recipe_in(journal) : recipe_in(manifest);
  if (!existing.empty() && existing == recipe) return {out, true};
  if (!overwrite)
    throw UsageError("output '" + out.string() + "' holds " +
                     (has_manifest ? "a dataset" : "an interrupted conversion") +
                     " made with different inputs or options; set the overwrite option to replace it");
  if (has_manifest && !has_journal) {
    fs::create_directories(staging);
    return {staging, false};
  }
  // An interrupted conversion is replaced in place. The new journal first, then the old
  // manifest, so a kill from here on leaves a folder that the same command resumes and nothing
  // that looks like a valid dataset.
  write_file_atomic(journal, nlohmann::json{{"recipe", recipe}}.dump() + "\n");
  fs::remove(manifest, ec);
  fs::remove(out / kFramesName, ec);
  fs::remove_all(out / kImagesDir, ec);
  return {out, false};
}

OutputStage::Guard::~Guard() {
  std::error_code ec;
  if (armed) fs::remove_all(dir, ec);
}

OutputStage::OutputStage(const fs::path& out, const std::string& recipe, bool overwrite)
    : out_(out),
      plan_(prepare_output(out, recipe, overwrite)),
      guard_{plan_.dir, plan_.dir != out},
      writer_(plan_.dir) {
  write_file_atomic(plan_.dir / kJournal, json{{"recipe", recipe}}.dump() + "\n");
}

void OutputStage::commit(Manifest manifest, const std::vector<Sequence>& sequences) {
  writer_.commit(std::move(manifest), sequences);
  std::error_code ec;
  fs::remove(plan_.dir / kJournal, ec);
  if (guard_.armed) {
    guard_.armed = false;
    fs::create_directories(plan_.dir / kImagesDir);  // (replaces the old images even when empty)
    finish_staged(out_);
  }
}

}  // namespace dgkit::convert::detail
