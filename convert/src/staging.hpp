#pragma once
// The output side of a conversion (internal to convert/src): the resume recipe and journal, and
// the staging of a replacement for a complete dataset, so that a killed run never leaves a
// half-written one.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "dgkit/convert/pipeline.hpp"

namespace dgkit::convert::detail {

inline constexpr const char* kJournal = ".dgkit-journal.json";
inline constexpr const char* kStaging = ".dgkit-staging";

// Digest of what decides the output: source kind, options, absolute inputs.
std::string recipe_of(const nlohmann::json& provenance, const std::vector<SourceSequence>& seqs,
                      const std::string& kind);

// Moves a complete staged dataset (out/.dgkit-staging) over out's files.
void finish_staged(const std::filesystem::path& out);

// Where a run writes and whether it resumes an interrupted one.
struct OutputPlan {
  std::filesystem::path dir;  // out, or out/.dgkit-staging when replacing a complete dataset
  bool resuming = false;
};

// Decides between a fresh run, a resumed one, and a refusal.
OutputPlan prepare_output(const std::filesystem::path& out, const std::string& recipe, bool overwrite);

}  // namespace dgkit::convert::detail
