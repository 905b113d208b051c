#pragma once
// Image files as 8-bit RGB: what the samples and dgkit.Dataset read. The pixels are exactly
// cv::imread(file, IMREAD_COLOR) converted BGR -> RGB; the common PNGs (8-bit, not interlaced:
// gray, gray + alpha, palette, RGB, RGBA) are decoded here, on libdeflate: 2.4x (a 200x100
// camera image) to 7x (a 400x200 route-map crop) faster than OpenCV's libpng, whose zlib inflate
// is most of a PNG's decode time. Every other file (16-bit, interlaced, JPEG, anything unusual
// or damaged) goes to OpenCV, so the result is always OpenCV's.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <vector>

namespace dgkit::sample {

struct RgbImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> pixels;  // height × width × 3, row-major, R G B
};

// Reads `file` into `out` (its buffer reused). Throws DataError naming the file when it cannot
// be opened or is not an image OpenCV decodes (truncated, wrong magic).
void read_rgb(const std::filesystem::path& file, RgbImage& out);
RgbImage read_rgb(const std::filesystem::path& file);

// Asks the kernel to start reading bytes [offset, offset + length) of `file` (length 0: to
// its end) into the page cache and returns at once (posix_fadvise WILLNEED); does nothing when
// the file cannot be opened (its reader then says why). A cold read of one file then overlaps
// the decode of another.
void read_ahead(const std::filesystem::path& file, std::uint64_t offset = 0, std::uint64_t length = 0);

// The fast path alone: true and the pixels in `out` when `data` is a well-formed PNG of the
// kinds above (every chunk's CRC, the zlib stream and its Adler-32, the filters and palette
// indices checked); false, `out` unspecified, for anything else, which OpenCV then decides.
bool decode_png(const std::uint8_t* data, std::size_t size, RgbImage& out);

}  // namespace dgkit::sample
