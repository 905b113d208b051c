#pragma once
// Packed crop files (docs/format.md#packed-route-map-crops): many crops of one sequence in one
// file, an index (frame → offset, length, CRC-32) at its head, each crop's interleaved RGB
// pixels compressed losslessly with zstd. Written in memory and renamed into place
// (write_file_atomic), so a file that exists is complete.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "dgkit/rasterize/raster.hpp"

namespace dgkit::rasterize {

inline constexpr const char* kPackExtension = ".dgcrops";
inline constexpr std::uint32_t kPackVersion = 1;

struct PackRecord {
  std::int64_t frame = 0;    // the frame's index in its sequence
  std::uint64_t offset = 0;  // of the compressed bytes, from the file's start
  std::uint32_t length = 0;  // compressed bytes
  std::uint32_t crc32 = 0;   // zlib CRC-32 of the compressed bytes
};

struct PackIndex {
  std::filesystem::path file;
  int width = 0, height = 0;
  std::vector<PackRecord> records;  // in file order
};

// zstd (--fast=3) of the crop's pixels: about 0.1 ms and 12 KiB for a 400×200 crop, against 0.7 ms
// and 10 KiB for OpenCV's fastest PNG (docs/dgraster.md#storage).
std::vector<std::uint8_t> compress_crop(const CropImage& img);

// Writes the crops (frame, compressed bytes; all width × height) as one pack file, atomically.
void write_pack(const std::filesystem::path& file, int width, int height,
                const std::vector<std::pair<std::int64_t, std::vector<std::uint8_t>>>& crops);

// Reads and checks the header and index (magic, version, codec, sizes, the index's CRC-32,
// records inside the file). DataError naming the file and what was expected otherwise.
PackIndex read_pack_index(const std::filesystem::path& file);

// The position in pack.records of the frame's crop, or nullopt when the pack does not hold it.
std::optional<std::size_t> find_record(const PackIndex& pack, std::int64_t frame);

// Reads one record, checks its CRC-32 and decompresses it (exactly width × height × 3 bytes).
// DataError naming the file, the record and the frame when it does not match.
CropImage read_pack_crop(const PackIndex& pack, std::size_t record);

}  // namespace dgkit::rasterize
