#pragma once
// The output side of a conversion (internal to convert/src): the resume recipe and journal, and
// the staging of a replacement for a complete dataset, so that a killed run never leaves a
// half-written one. convert() writes through one OutputStage.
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

// One run's output: the folder it writes (prepare_output), the journal there that lets a killed
// run resume, and the commit that writes the dataset and swaps a staged replacement into place.
// A run that ends before commit() (an exception, a full disk) removes its staging folder, and the
// old dataset stays as it was.
class OutputStage {
 public:
  // Decides where to write (UsageError when out holds something else) and writes the journal.
  OutputStage(const std::filesystem::path& out, const std::string& recipe, bool overwrite);
  OutputStage(const OutputStage&) = delete;
  OutputStage& operator=(const OutputStage&) = delete;

  const std::filesystem::path& dir() const { return plan_.dir; }
  bool resuming() const { return plan_.resuming; }
  DatasetWriter& writer() { return writer_; }

  // Writes frames.csv and dataset.json, removes the journal, and moves a staged dataset over the
  // old one's files.
  void commit(Manifest manifest, const std::vector<Sequence>& sequences);

 private:
  struct Guard {  // removes dir unless disarmed (a member, so it runs when a later one throws)
    std::filesystem::path dir;
    bool armed = false;
    ~Guard();
  };
  std::filesystem::path out_;
  OutputPlan plan_;
  Guard guard_;
  DatasetWriter writer_;
};

}  // namespace dgkit::convert::detail
