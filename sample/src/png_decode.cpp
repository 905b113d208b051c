// decode_png (image.hpp): 8-bit, non-interlaced PNGs on libdeflate, following the PNG
// specification (https://www.w3.org/TR/png/): the chunk layout, one zlib stream over the IDAT
// chunks, the five row filters, the colour types. It accepts only what libpng reads without a
// warning and OpenCV turns into RGB by plain rules (alpha and tRNS dropped, gray replicated,
// palette looked up, no gamma): anything else returns false and OpenCV decides.
#include <libdeflate.h>

#include <cstdlib>
#include <cstring>
#include <memory>

#include "dgkit/sample/image.hpp"

namespace dgkit::sample {

namespace {

constexpr std::uint8_t kSignature[8] = {137, 80, 78, 71, 13, 10, 26, 10};
// Larger images go to OpenCV (which has its own limit, 2^30 pixels): a corrupt header then
// cannot make this path allocate gigabytes.
constexpr std::uint64_t kMaxPixels = std::uint64_t(1) << 26;

constexpr std::size_t kMaxDeflateRatio = 1100;

enum Colour : std::uint8_t { kGray = 0, kRgb = 2, kPalette = 3, kGrayAlpha = 4, kRgba = 6 };

struct Png {
  std::uint32_t width = 0, height = 0;
  Colour colour = kGray;
  int bpp = 1;  // bytes per pixel of the decoded rows
  const std::uint8_t* palette = nullptr;
  std::size_t palette_entries = 0;
  std::vector<std::pair<const std::uint8_t*, std::size_t>> idat;  // each IDAT's data, in file order
};

std::uint32_t be32(const std::uint8_t* p) {
  return std::uint32_t(p[0]) << 24 | std::uint32_t(p[1]) << 16 | std::uint32_t(p[2]) << 8 | std::uint32_t(p[3]);
}

bool is_type(const std::uint8_t* t, const char* name) { return std::memcmp(t, name, 4) == 0; }

// IHDR: width, height, bit depth 8, a colour type, compression 0, filter 0, no interlace.
bool read_header(const std::uint8_t* d, Png& png) {
  png.width = be32(d);
  png.height = be32(d + 4);
  if (png.width == 0 || png.height == 0 || png.width > 0x7fffffffu || png.height > 0x7fffffffu) return false;
  if (std::uint64_t(png.width) * png.height > kMaxPixels) return false;
  if (d[8] != 8 || d[10] != 0 || d[11] != 0 || d[12] != 0) return false;
  switch (d[9]) {
    case kGray: png.bpp = 1; break;
    case kRgb: png.bpp = 3; break;
    case kPalette: png.bpp = 1; break;
    case kGrayAlpha: png.bpp = 2; break;
    case kRgba: png.bpp = 4; break;
    default: return false;
  }
  png.colour = Colour(d[9]);
  return true;
}

// Ancillary chunks that could change what OpenCV makes of the file (EXIF orientation, APNG
// frames): those files go to OpenCV.
bool changes_the_image(const std::uint8_t* t) {
  return is_type(t, "eXIf") || is_type(t, "acTL") || is_type(t, "fcTL") || is_type(t, "fdAT");
}

// Handles one chunk after IHDR; false where the file is not for this path. `done` at IEND.
bool read_chunk(const std::uint8_t* type, const std::uint8_t* data, std::uint32_t len, Png& png, bool& done) {
  const bool after_idat = !png.idat.empty();
  if (is_type(type, "IDAT")) {
    if (png.colour == kPalette && !png.palette) return false;
    png.idat.emplace_back(data, len);
    return true;
  }
  if (is_type(type, "IEND")) {
    done = true;
    return len == 0 && after_idat;
  }
  if (after_idat) png.idat.emplace_back(nullptr, 0);  // marks the end of the IDAT run (parse checks it)
  if (is_type(type, "PLTE")) {
    if (png.palette || after_idat || len == 0 || len % 3 != 0 || len > 3 * 256) return false;
    if (png.colour == kGray || png.colour == kGrayAlpha) return false;
    png.palette = data;
    png.palette_entries = len / 3;
    return true;
  }
  if (!(type[0] & 0x20)) return false;  // another critical chunk (IHDR again, or unknown)
  return !changes_the_image(type);
}

// Walks the chunks: signature, IHDR first, every CRC-32, IDATs in one run, IEND.
bool parse(const std::uint8_t* d, std::size_t n, Png& png) {
  if (n < 8 || std::memcmp(d, kSignature, 8) != 0) return false;
  bool done = false, header = false;
  for (std::size_t pos = 8; !done;) {
    if (n - pos < 12) return false;  // truncated, or no IEND
    const std::uint32_t len = be32(d + pos);
    if (len > 0x7fffffffu || len > n - pos - 12) return false;
    const std::uint8_t* type = d + pos + 4;
    for (int k = 0; k < 4; ++k)
      if (!((type[k] | 0x20) >= 'a' && (type[k] | 0x20) <= 'z')) return false;
    if (libdeflate_crc32(0, type, len + 4) != be32(type + 4 + len)) return false;
    if (!header) {
      if (!is_type(type, "IHDR") || len != 13 || !read_header(type + 4, png)) return false;
      header = true;
    } else if (!read_chunk(type, type + 4, len, png, done)) {
      return false;
    }
    pos += 12 + std::size_t(len);
  }
  // IDATs in one run: the end marker of read_chunk may only be last.
  for (std::size_t k = 0; k + 1 < png.idat.size(); ++k)
    if (!png.idat[k].first && png.idat[k + 1].first) return false;
  return true;
}

struct FreeDecompressor {
  void operator()(libdeflate_decompressor* d) const { libdeflate_free_decompressor(d); }
};

// Inflates the IDAT data into `raw` (height rows of 1 + width × bpp bytes), all of it: the
// stream must end exactly there, with nothing after it.
bool inflate(const Png& png, std::vector<std::uint8_t>& raw) {
  thread_local std::unique_ptr<libdeflate_decompressor, FreeDecompressor> dec(libdeflate_alloc_decompressor());
  thread_local std::vector<std::uint8_t> joined;
  if (!dec) return false;
  const std::uint8_t* in = png.idat.front().first;
  std::size_t in_n = png.idat.front().second;
  if (png.idat.size() > 1) {
    joined.clear();
    for (const auto& [p, k] : png.idat) joined.insert(joined.end(), p, p + k);
    in = joined.data();
    in_n = joined.size();
  }
  const std::size_t raw_bytes = std::size_t(png.height) * (1 + std::size_t(png.width) * png.bpp);
  // Deflate expands at most ~1032:1: a header claiming more than the data can hold is left to
  // OpenCV rather than allocated for here.
  if (raw_bytes / kMaxDeflateRatio > in_n) return false;
  raw.resize(raw_bytes);
  std::size_t used_in = 0, used_out = 0;
  const auto r = libdeflate_zlib_decompress_ex(dec.get(), in, in_n, raw.data(), raw.size(), &used_in, &used_out);
  return r == LIBDEFLATE_SUCCESS && used_in == in_n && used_out == raw.size();
}

std::uint8_t paeth(int a, int b, int c) {
  const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  return std::uint8_t(pa <= pb && pa <= pc ? a : pb <= pc ? b : c);
}

// The Sub filter with the left pixel in registers (l0..l3): written as cur[i] += cur[i - B],
// each byte waits on the store of byte i - B, which made it most of a crop's decode time.
template <std::size_t B>
void unfilter_sub(std::uint8_t* cur, std::size_t n) {
  std::uint8_t l0 = cur[0], l1 = B > 1 ? cur[1] : 0, l2 = B > 2 ? cur[2] : 0, l3 = B > 3 ? cur[3] : 0;
  for (std::size_t i = B; i < n; i += B) {
    cur[i] = l0 = std::uint8_t(cur[i] + l0);
    if constexpr (B > 1) cur[i + 1] = l1 = std::uint8_t(cur[i + 1] + l1);
    if constexpr (B > 2) cur[i + 2] = l2 = std::uint8_t(cur[i + 2] + l2);
    if constexpr (B > 3) cur[i + 3] = l3 = std::uint8_t(cur[i + 3] + l3);
  }
}

// Undoes one row's filter in place; prev is the row above, unfiltered (zeros for the first).
bool unfilter_row(int filter, std::uint8_t* cur, const std::uint8_t* prev, std::size_t n, std::size_t bpp) {
  switch (filter) {
    case 0: return true;
    case 1:
      if (bpp == 1) unfilter_sub<1>(cur, n);
      if (bpp == 2) unfilter_sub<2>(cur, n);
      if (bpp == 3) unfilter_sub<3>(cur, n);
      if (bpp == 4) unfilter_sub<4>(cur, n);
      return true;
    case 2:
      for (std::size_t i = 0; i < n; ++i) cur[i] = std::uint8_t(cur[i] + prev[i]);
      return true;
    case 3:
      for (std::size_t i = 0; i < bpp; ++i) cur[i] = std::uint8_t(cur[i] + (prev[i] >> 1));
      for (std::size_t i = bpp; i < n; ++i) cur[i] = std::uint8_t(cur[i] + ((cur[i - bpp] + prev[i]) >> 1));
      return true;
    case 4:
      for (std::size_t i = 0; i < bpp; ++i) cur[i] = std::uint8_t(cur[i] + prev[i]);
      for (std::size_t i = bpp; i < n; ++i) cur[i] = std::uint8_t(cur[i] + paeth(cur[i - bpp], prev[i], prev[i - bpp]));
      return true;
    default: return false;  // libpng: "bad adaptive filter value"
  }
}

// One unfiltered row (width × bpp bytes) as width RGB pixels.
bool row_to_rgb(const Png& png, const std::uint8_t* row, std::uint8_t* rgb) {
  const std::size_t w = png.width;
  switch (png.colour) {
    case kRgb: std::memcpy(rgb, row, 3 * w); return true;
    case kRgba:
      for (std::size_t x = 0; x < w; ++x) std::memcpy(rgb + 3 * x, row + 4 * x, 3);
      return true;
    case kGray:
    case kGrayAlpha:
      for (std::size_t x = 0; x < w; ++x) rgb[3 * x] = rgb[3 * x + 1] = rgb[3 * x + 2] = row[x * std::size_t(png.bpp)];
      return true;
    case kPalette:
      for (std::size_t x = 0; x < w; ++x) {
        if (row[x] >= png.palette_entries) return false;  // libpng warns; OpenCV decides
        std::memcpy(rgb + 3 * x, png.palette + 3 * std::size_t(row[x]), 3);
      }
      return true;
  }
  return false;
}

}  // namespace

bool decode_png(const std::uint8_t* data, std::size_t size, RgbImage& out) {
  Png png;
  thread_local std::vector<std::uint8_t> raw, zeros;
  if (!parse(data, size, png)) return false;
  while (!png.idat.empty() && !png.idat.back().first) png.idat.pop_back();
  if (png.idat.empty() || !inflate(png, raw)) return false;
  const std::size_t n = std::size_t(png.width) * png.bpp, bpp = std::size_t(png.bpp);
  zeros.assign(n, 0);
  out.width = int(png.width);
  out.height = int(png.height);
  out.pixels.resize(std::size_t(png.width) * png.height * 3);
  const std::uint8_t* prev = zeros.data();
  for (std::size_t y = 0; y < png.height; ++y) {
    std::uint8_t* row = raw.data() + y * (n + 1);
    if (!unfilter_row(row[0], row + 1, prev, n, bpp)) return false;
    if (!row_to_rgb(png, row + 1, out.pixels.data() + y * 3 * std::size_t(png.width))) return false;
    prev = row + 1;
  }
  return true;
}

}  // namespace dgkit::sample
