#pragma once
// Checks the route-map crop sets of a dataset (DATASET/routemaps/<name>/ with an index.csv),
// for dgconvert validate: every row's crop exists; for packed sets every pack's header and
// index, that each listed frame is in its pack, and with checksums every record's CRC-32 and
// size after decompression and each pack's size and SHA-256 against routemaps.json's "files".
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "dgkit/core/dataset.hpp"

namespace dgkit::rasterize {

struct CropSetReport {
  std::string name;
  std::string store;       // "png" or "packed"
  std::int64_t crops = 0;  // rows of index.csv
  std::int64_t packs = 0;  // pack files (packed sets)
};

// DataError naming the file (and record) and what was expected at the first problem.
std::vector<CropSetReport> validate_crop_sets(const Dataset& ds, bool checksums);

// One row of a set's index.csv: the crop of frame `index` of `sequence` is `image` (a PNG file
// or a pack, relative to the dataset); `line` is its line in the file.
struct CropIndexRow {
  std::string sequence, image;
  std::int64_t index = 0, line = 0;
};

// Reads an index.csv: a header naming the columns sequence, index and image (any order, others
// ignored), then one row per crop; CRLF line ends and blank lines are accepted. DataError naming
// the file and line for a missing column, a short row, a non-integer index or an image path
// that leaves the dataset.
std::vector<CropIndexRow> read_crop_index(const std::filesystem::path& file);

}  // namespace dgkit::rasterize
