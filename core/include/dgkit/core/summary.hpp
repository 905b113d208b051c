#pragma once
// What `dgconvert info` reports about a dataset.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "dgkit/core/dataset.hpp"

namespace dgkit {

struct SequenceSummary {
  std::string name, env;
  std::int64_t frames = 0;
  double duration_s = 0.0;
  double distance_m = 0.0;                                    // sum of 3-D steps between consecutive frames
  double speed_min = 0.0, speed_max = 0.0, speed_mean = 0.0;  // m/s
};

struct DatasetSummary {
  std::string source_kind, frame;
  std::int64_t frames = 0;
  double duration_s = 0.0, distance_m = 0.0, speed_min = 0.0, speed_max = 0.0;
  std::vector<SequenceSummary> sequences;
  std::map<std::string, std::int64_t> frames_by_env;
  std::map<std::string, std::int64_t> qa_by_kind;
};

DatasetSummary summarize(const Dataset& ds);
std::string summary_text(const DatasetSummary& s);
std::string summary_json(const DatasetSummary& s);  // pretty JSON object

}  // namespace dgkit
