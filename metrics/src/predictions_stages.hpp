#pragma once
// The stages of read_predictions() (predictions.cpp), exposed to the unit tests.
#include <cstdint>
#include <string>
#include <string_view>

#include "dgkit/metrics/predictions.hpp"

namespace dgkit::metrics::detail {

// Where each column of a predictions file is (-1: absent) and how many fields a row has.
struct PredictionColumns {
  int sequence = -1, index = -1, t = -1, x = -1, y = -1, mode = -1, prob = -1;
  std::size_t count = 0;
  bool modes() const { return mode >= 0; }
};

// The header line (columns in any order, unknown ones ignored). DataError(file, 1) for a column
// given twice, a missing required one, or mode without prob (or the reverse).
PredictionColumns parse_prediction_header(std::string_view line, const std::string& file);

// One data row (line number n) into rows. DataError(file, n) for a wrong field count, an empty
// sequence, a number or integer that does not parse (the builder checks the rest).
void parse_prediction_row(std::string_view line, const PredictionColumns& c, const std::string& file, std::int64_t n,
                          PredictionsBuilder& rows);

}  // namespace dgkit::metrics::detail
