// dgconvert validate DIR
#include <iostream>
#include <memory>

#include "../common/cli.hpp"
#include "commands.hpp"
#include "dgkit/core/dataset.hpp"
#include "dgkit/core/error.hpp"
#ifdef DGKIT_HAVE_RASTERIZE
#include "dgkit/rasterize/crop_set.hpp"
#endif

namespace dgkit::tools::dgconvert {

namespace {
struct ValidateArgs {
  std::string dir;
  bool json = false;
  bool no_checksums = false;
};

// The route-map crop sets (rasterize::validate_crop_sets) as JSON and as lines of text; a
// dgconvert built without dgkit::rasterize says it did not check them (JSON null).
void check_crop_sets(const Dataset& ds, bool checksums, nlohmann::json& sets_json, std::string& sets_text) {
#ifdef DGKIT_HAVE_RASTERIZE
  sets_json = nlohmann::json::array();
  for (const auto& s : rasterize::validate_crop_sets(ds, checksums)) {
    sets_json.push_back({{"name", s.name}, {"store", s.store}, {"crops", s.crops}, {"packs", s.packs}});
    sets_text += "\nroute maps '" + s.name + "': " + std::to_string(s.crops) + " crops (" + s.store +
                 (s.store == "packed" ? ", " + std::to_string(s.packs) + " packs" : "") + ")" +
                 (checksums ? " checked" : "");
  }
#else
  sets_json = nullptr;
  if (std::filesystem::exists(ds.root / "routemaps"))
    sets_text =
        "\nroute maps not checked: this dgconvert was built without dgkit::rasterize "
        "(DGKIT_WITH_CGAL/DGKIT_WITH_EMBREE OFF)";
#endif
}
}  // namespace

void add_validate(CLI::App& app) {
  auto a = std::make_shared<ValidateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "validate", "check a dgkit dataset: manifest, frames.csv, paths, checksums (exit 1 if invalid)");
  cmd->add_option("dataset", a->dir, "dataset folder")->required();
  cmd->add_flag("--json", a->json, "print the result as JSON");
  cmd->add_flag("--no-checksums", a->no_checksums, "skip hashing the images (frames.csv is still checked)");
  cmd->callback([a] {
    ReadOptions ro;
    ro.verify_checksums = !a->no_checksums;
    try {
      const Dataset ds = read_dataset(a->dir, ro);
      nlohmann::json sets_json;
      std::string sets_text;
      check_crop_sets(ds, !a->no_checksums, sets_json, sets_text);
      std::int64_t frames = 0;
      for (const auto& s : ds.sequences) frames += static_cast<std::int64_t>(s.frames.size());
      if (a->json)
        std::cout << nlohmann::json{{"valid", true},
                                    {"dataset", a->dir},
                                    {"sequences", ds.sequences.size()},
                                    {"frames", frames},
                                    {"files_checked", ds.manifest.files.size()},
                                    {"checksums", !a->no_checksums},
                                    {"routemaps", sets_json}}
                         .dump(2)
                  << "\n";
      else
        std::cout << a->dir << ": valid dgkit dataset v" << ds.manifest.format_version << ", " << ds.sequences.size()
                  << " sequence(s), " << frames << " frames, " << ds.manifest.files.size() << " files"
                  << (a->no_checksums ? " (images not hashed)" : " checksummed") << sets_text << "\n";
    } catch (const DataError& e) {
      if (a->json)
        std::cout << nlohmann::json{{"valid", false},
                                    {"dataset", a->dir},
                                    {"error", e.what()},
                                    {"file", e.file()},
                                    {"line", e.line()}}
                         .dump(2)
                  << "\n";
      throw;
    }
  });
}

}  // namespace dgkit::tools::dgconvert
