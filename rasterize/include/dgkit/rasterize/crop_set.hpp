#pragma once
// Checks the route-map crop sets of a dataset (DATASET/routemaps/<name>/ with an index.csv),
// for dgconvert validate: every row's crop exists; for packed sets every pack's header and
// index, that each listed frame is in its pack, and with checksums every record's CRC-32 and
// size after decompression and each pack's size and SHA-256 against routemaps.json's "files".
#include <cstdint>
#include <string>
#include <vector>

#include "dgkit/core/dataset.hpp"

namespace dgkit::rasterize {

struct CropSetReport {
  std::string name;
  std::string store;         // "png" or "packed"
  std::int64_t crops = 0;    // rows of index.csv
  std::int64_t packs = 0;    // pack files (packed sets)
};

// DataError naming the file (and record) and what was expected at the first problem.
std::vector<CropSetReport> validate_crop_sets(const Dataset& ds, bool checksums);

}  // namespace dgkit::rasterize
