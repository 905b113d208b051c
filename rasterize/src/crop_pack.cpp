// Packed crop files (crop_pack.hpp; byte layout in docs/format.md#packed-route-map-crops).
#include "dgkit/rasterize/crop_pack.hpp"

#include <zlib.h>
#include <zstd.h>

#include <cstring>
#include <fstream>

#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"

namespace dgkit::rasterize {

namespace {

constexpr char kMagic[8] = {'D', 'G', 'C', 'R', 'O', 'P', 'S', '\0'};
constexpr std::uint32_t kCodecZstdRgb = 1;
constexpr std::size_t kHeaderBytes = 40;
constexpr std::size_t kRecordBytes = 24;
constexpr int kZstdLevel = -3;  // zstd --fast=3: 20 % faster than level 1, 28 % larger (docs/dgraster.md#storage)

std::uint32_t crc_of(const std::uint8_t* p, std::size_t n) {
  return static_cast<std::uint32_t>(crc32(crc32(0L, Z_NULL, 0), p, static_cast<uInt>(n)));
}

template <class T>
void put(std::vector<std::uint8_t>& out, std::size_t at, T v) {
  for (std::size_t i = 0; i < sizeof(T); ++i)
    out[at + i] = static_cast<std::uint8_t>(static_cast<std::uint64_t>(v) >> (8 * i));
}

template <class T>
T get(const std::uint8_t* p) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < sizeof(T); ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return static_cast<T>(v);
}

std::string record_name(std::size_t i, std::int64_t frame) {
  return "record " + std::to_string(i) + " (frame " + std::to_string(frame) + ")";
}

}  // namespace

std::vector<std::uint8_t> compress_crop(const CropImage& img) {
  // One context and one worst-case buffer per thread: a fresh 240 KB buffer per crop would be
  // mapped and faulted in every time (glibc serves it with mmap), several times zstd's cost.
  thread_local std::unique_ptr<ZSTD_CCtx, decltype(&ZSTD_freeCCtx)> ctx(ZSTD_createCCtx(), ZSTD_freeCCtx);
  thread_local std::vector<std::uint8_t> buf;
  buf.resize(ZSTD_compressBound(img.pixels.size()));
  const std::size_t n =
      ZSTD_compressCCtx(ctx.get(), buf.data(), buf.size(), img.pixels.data(), img.pixels.size(), kZstdLevel);
  if (ZSTD_isError(n)) throw std::runtime_error(std::string("zstd: ") + ZSTD_getErrorName(n));
  return {buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n)};
}

void write_pack(const std::filesystem::path& file, int width, int height,
                const std::vector<std::pair<std::int64_t, std::vector<std::uint8_t>>>& crops) {
  std::size_t payload = 0;
  for (const auto& c : crops) payload += c.second.size();
  const std::size_t index_bytes = crops.size() * kRecordBytes;
  std::vector<std::uint8_t> out(kHeaderBytes + index_bytes + payload);
  std::memcpy(out.data(), kMagic, sizeof kMagic);
  put<std::uint32_t>(out, 8, kPackVersion);
  put<std::uint32_t>(out, 12, kCodecZstdRgb);
  put<std::uint32_t>(out, 16, static_cast<std::uint32_t>(width));
  put<std::uint32_t>(out, 20, static_cast<std::uint32_t>(height));
  put<std::uint32_t>(out, 24, static_cast<std::uint32_t>(crops.size()));
  put<std::uint64_t>(out, 32, payload);
  std::uint64_t offset = kHeaderBytes + index_bytes;
  for (std::size_t i = 0; i < crops.size(); ++i) {
    const auto& [frame, bytes] = crops[i];
    const std::size_t at = kHeaderBytes + i * kRecordBytes;
    put<std::int64_t>(out, at, frame);
    put<std::uint64_t>(out, at + 8, offset);
    put<std::uint32_t>(out, at + 16, static_cast<std::uint32_t>(bytes.size()));
    put<std::uint32_t>(out, at + 20, crc_of(bytes.data(), bytes.size()));
    std::memcpy(out.data() + offset, bytes.data(), bytes.size());
    offset += bytes.size();
  }
  put<std::uint32_t>(out, 28, crc_of(out.data() + kHeaderBytes, index_bytes));
  write_file_atomic(file, out);
}

PackIndex read_pack_index(const std::filesystem::path& file) {
  const std::string f = file.string();
  std::ifstream in(file, std::ios::binary);
  if (!in) throw DataError(f, 0, "cannot open the crop pack");
  std::uint8_t h[kHeaderBytes];
  if (!in.read(reinterpret_cast<char*>(h), kHeaderBytes))
    throw DataError(f, 0, "truncated crop pack: expected a " + std::to_string(kHeaderBytes) + "-byte header");
  if (std::memcmp(h, kMagic, sizeof kMagic) != 0) throw DataError(f, 0, "not a dgkit crop pack (magic 'DGCROPS')");
  if (get<std::uint32_t>(h + 8) != kPackVersion)
    throw DataError(f, 0, "crop pack version " + std::to_string(get<std::uint32_t>(h + 8)) + ", expected 1");
  if (get<std::uint32_t>(h + 12) != kCodecZstdRgb)
    throw DataError(f, 0, "crop pack codec " + std::to_string(get<std::uint32_t>(h + 12)) + ", expected 1 (zstd RGB)");
  PackIndex p;
  p.file = file;
  p.width = static_cast<int>(get<std::uint32_t>(h + 16));
  p.height = static_cast<int>(get<std::uint32_t>(h + 20));
  const std::uint32_t count = get<std::uint32_t>(h + 24);
  const std::uint64_t payload = get<std::uint64_t>(h + 32);
  if (p.width < 1 || p.width > 8192 || p.height < 1 || p.height > 8192)
    throw DataError(f, 0,
                    "crop pack size " + std::to_string(p.width) + "x" + std::to_string(p.height) + " out of range");
  const std::uint64_t index_bytes = std::uint64_t(count) * kRecordBytes, expect = kHeaderBytes + index_bytes + payload;
  const std::uint64_t size = std::filesystem::file_size(file);
  if (size != expect)
    throw DataError(f, 0,
                    "crop pack of " + std::to_string(size) + " bytes, the header says " + std::to_string(expect) +
                        " (truncated or appended to)");
  std::vector<std::uint8_t> idx(index_bytes);
  in.read(reinterpret_cast<char*>(idx.data()), static_cast<std::streamsize>(index_bytes));
  if (crc_of(idx.data(), idx.size()) != get<std::uint32_t>(h + 28))
    throw DataError(f, 0, "crop pack index: CRC-32 mismatch (corrupt)");
  std::uint64_t next = kHeaderBytes + index_bytes;
  for (std::uint32_t i = 0; i < count; ++i) {
    const std::uint8_t* r = idx.data() + std::size_t(i) * kRecordBytes;
    PackRecord rec{get<std::int64_t>(r), get<std::uint64_t>(r + 8), get<std::uint32_t>(r + 16),
                   get<std::uint32_t>(r + 20)};
    if (rec.offset != next || rec.offset + rec.length > size)
      throw DataError(f, 0,
                      record_name(i, rec.frame) + ": offset " + std::to_string(rec.offset) + " length " +
                          std::to_string(rec.length) + ", expected to start at " + std::to_string(next));
    next += rec.length;
    p.records.push_back(rec);
  }
  return p;
}

std::optional<std::size_t> find_record(const PackIndex& pack, std::int64_t frame) {
  for (std::size_t r = 0; r < pack.records.size(); ++r)
    if (pack.records[r].frame == frame) return r;
  return std::nullopt;
}

CropImage read_pack_crop(const PackIndex& pack, std::size_t i) {
  const PackRecord& rec = pack.records.at(i);
  const std::string f = pack.file.string();
  std::ifstream in(pack.file, std::ios::binary);
  std::vector<std::uint8_t> bytes(rec.length);
  in.seekg(static_cast<std::streamoff>(rec.offset));
  if (!in || !in.read(reinterpret_cast<char*>(bytes.data()), rec.length))
    throw DataError(f, 0, record_name(i, rec.frame) + ": cannot read " + std::to_string(rec.length) + " bytes");
  if (crc_of(bytes.data(), bytes.size()) != rec.crc32)
    throw DataError(f, 0, record_name(i, rec.frame) + ": CRC-32 mismatch (corrupt)");
  CropImage img;
  img.width = pack.width;
  img.height = pack.height;
  img.pixels.resize(std::size_t(pack.width) * pack.height * 3);
  const std::size_t n = ZSTD_decompress(img.pixels.data(), img.pixels.size(), bytes.data(), bytes.size());
  if (ZSTD_isError(n) || n != img.pixels.size())
    throw DataError(f, 0,
                    record_name(i, rec.frame) + ": does not decompress to " + std::to_string(img.pixels.size()) +
                        " bytes (" + (ZSTD_isError(n) ? ZSTD_getErrorName(n) : std::to_string(n) + " bytes") + ")");
  return img;
}

}  // namespace dgkit::rasterize
