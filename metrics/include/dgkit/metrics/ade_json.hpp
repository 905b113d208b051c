#pragma once
// The JSON document of `dgeval --ade --format json` (docs/dgeval.md#json). One writer for the
// tool and the Python module's dgkit.evaluate, so both return the same keys and values.
#include <nlohmann/json.hpp>
#include <string>

#include "dgkit/metrics/ade.hpp"

namespace dgkit::metrics {

// One group's figures; non-finite values are null. ci95 only when with_ci.
nlohmann::ordered_json metrics_json(const Metrics& m, bool with_ci);

// The whole document: "all" figures at the top level, the groups under "by", and the options
// that shaped them. dataset and predictions are the names to record.
nlohmann::ordered_json ade_json(const EvalReport& r, const EvalOptions& eo, const std::string& dataset,
                                const std::string& predictions);

}  // namespace dgkit::metrics
