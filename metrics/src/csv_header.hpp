#pragma once
// Private to metrics/src: the header line of a CSV whose columns are found by name (predictions
// and frame tags files).
#include <initializer_list>
#include <string>
#include <string_view>
#include <utility>

#include "dgkit/core/error.hpp"
#include "dgkit/core/text.hpp"

namespace dgkit::metrics::detail {

// Sets each named column's slot to its position in the header line of file f (slots of absent
// columns keep their value, -1 by convention; other columns are ignored) and returns the number
// of fields. A named column that appears twice is a DataError at line 1.
inline std::size_t locate_columns(std::string_view line, const std::string& f,
                                  std::initializer_list<std::pair<std::string_view, int*>> columns) {
  const auto cols = text::split(line, ',');
  for (std::size_t i = 0; i < cols.size(); ++i) {
    const auto name = text::trim(cols[i]);
    for (const auto& [want, slot] : columns) {
      if (name != want) continue;
      if (*slot >= 0) throw DataError(f, 1, "column '" + std::string(name) + "' appears twice");
      *slot = static_cast<int>(i);
    }
  }
  return cols.size();
}

}  // namespace dgkit::metrics::detail
