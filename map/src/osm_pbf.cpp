// read_pbf_roads (osm_pbf.hpp): the file mapped, its blobs found by their headers, each data
// blob inflated (libdeflate) and decoded (osm_pbf_block.cpp) on a pool of threads, and the
// blocks handed to the road handler in file order while the pool works ahead.
#include "osm_pbf.hpp"

#include <fcntl.h>
#include <libdeflate.h>
#include <lz4.h>
#include <osmium/io/detail/pbf.hpp>
#include <osmium/io/detail/pbf_decoder.hpp>
#include <osmium/io/error.hpp>
#include <protozero/exception.hpp>
#include <protozero/pbf_reader.hpp>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <condition_variable>
#include <cstring>
#include <exception>
#include <memory>
#include <mutex>
#include <optional>
#include <string_view>
#include <thread>
#include <vector>

#include "dgkit/core/error.hpp"
#include "osm_pbf_block.hpp"

namespace dgkit::map::detail {

namespace {

// The whole file, read-only, mapped (a country extract is not copied into memory).
class MappedFile {
 public:
  explicit MappedFile(const std::string& file) {
    const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) throw DataError(file, 0, std::string("cannot open the map: ") + std::strerror(errno));
    struct stat st {};
    if (::fstat(fd, &st) == 0 && st.st_size > 0) {
      size_ = static_cast<std::size_t>(st.st_size);
      // Populated at once: a page fault per 4 KiB page would cost ~13 µs each on these VMs.
      void* p = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
      if (p != MAP_FAILED) data_ = static_cast<const char*>(p);
    }
    ::close(fd);
    if (size_ > 0 && data_ == nullptr) throw DataError(file, 0, "cannot map the map file into memory");
  }
  ~MappedFile() {
    if (data_) ::munmap(const_cast<char*>(data_), size_);
  }
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  std::string_view view() const { return {data_, size_}; }

 private:
  const char* data_ = nullptr;
  std::size_t size_ = 0;
};

struct BlobRef {
  std::string_view blob;   // the Blob message
  std::size_t offset = 0;  // of its BlobHeader's length in the file, for messages
};

std::string where(std::size_t index, std::size_t offset) {
  return "blob " + std::to_string(index) + " (byte " + std::to_string(offset) + ")";
}

// The type and size of the blob after the header at pos, with libosmium's checks.
std::size_t blob_size(std::string_view header, const char* expected) {
  protozero::pbf_reader h(header.data(), header.size());
  std::string_view type;
  std::size_t size = 0;
  while (h.next()) {
    if (h.tag_and_type() == protozero::tag_and_type(1, protozero::pbf_wire_type::length_delimited)) {
      const auto v = h.get_view();
      type = {v.data(), v.size()};
    } else if (h.tag_and_type() == protozero::tag_and_type(3, protozero::pbf_wire_type::varint)) {
      size = static_cast<std::size_t>(h.get_int32());
    } else {
      h.skip();
    }
  }
  if (size == 0) throw osmium::pbf_error{"PBF format error: BlobHeader.datasize missing or zero."};
  // libosmium compares the type's bytes as a prefix of the expected name: an absent type matches.
  if (!type.empty() && std::strncmp(expected, type.data(), type.size()) != 0)
    throw osmium::pbf_error{"blob does not have expected type (OSMHeader in first blob, OSMData in following blobs)"};
  return size;
}

// Every blob of the file, header first, as libosmium's PBF reader walks them.
std::vector<BlobRef> index_blobs(std::string_view file) {
  using osmium::io::detail::max_blob_header_size;
  using osmium::io::detail::max_uncompressed_blob_size;
  std::vector<BlobRef> blobs;
  std::size_t pos = 0;
  while (file.size() - pos >= 4) {
    const auto* p = reinterpret_cast<const unsigned char*>(file.data() + pos);
    const std::uint32_t header =
        (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | std::uint32_t{p[3]};
    if (header > static_cast<std::uint32_t>(max_blob_header_size))
      throw osmium::pbf_error{"invalid BlobHeader size (> max_blob_header_size)"};
    if (file.size() - pos - 4 < header) throw osmium::pbf_error{"unexpected EOF"};
    const std::size_t size = blob_size(file.substr(pos + 4, header), blobs.empty() ? "OSMHeader" : "OSMData");
    if (size > max_uncompressed_blob_size) throw osmium::pbf_error{"invalid blob size: " + std::to_string(size)};
    if (file.size() - pos - 4 - header < size) throw osmium::pbf_error{"unexpected EOF"};
    blobs.push_back({file.substr(pos + 4 + header, size), pos});
    pos += 4 + header + size;
  }
  return blobs;
}

// libosmium's decode_blob, with libdeflate in place of zlib (and liblz4 for lz4 blobs, which
// libosmium reads too): the blob's content, in out when inflated.
std::string_view inflate(std::string_view blob_data, libdeflate_decompressor* d, std::vector<char>& out) {
  using osmium::io::detail::max_uncompressed_blob_size;
  protozero::pbf_reader blob(blob_data.data(), blob_data.size());
  std::int32_t raw_size = 0;
  std::string_view compressed;
  bool lz4 = false;
  while (blob.next()) {
    switch (blob.tag()) {
      case 1: {
        const auto v = blob.get_view();
        if (v.size() > max_uncompressed_blob_size) throw osmium::pbf_error{"illegal blob size"};
        return {v.data(), v.size()};
      }
      case 2:
        raw_size = blob.get_int32();
        if (raw_size <= 0 || std::uint32_t(raw_size) > max_uncompressed_blob_size)
          throw osmium::pbf_error{"illegal blob size"};
        break;
      case 3:
      case 6: {
        const auto v = blob.get_view();
        compressed = {v.data(), v.size()};
        lz4 = blob.tag() == 6;
        break;
      }
      case 4: throw osmium::pbf_error{"lzma blobs not supported"};
      case 7: throw osmium::pbf_error{"zstd blobs not supported"};
      default: throw osmium::pbf_error{"unknown compression"};
    }
  }
  if (compressed.empty() || raw_size == 0) throw osmium::pbf_error{"blob contains no data"};
  out.resize(static_cast<std::size_t>(raw_size));
  if (lz4) {
    const int got = LZ4_decompress_safe(compressed.data(), out.data(), static_cast<int>(compressed.size()), raw_size);
    if (got != raw_size) throw osmium::io_error{"failed to uncompress data (lz4)"};
    return {out.data(), out.size()};
  }
  std::size_t got = 0;
  const auto r = libdeflate_zlib_decompress(d, compressed.data(), compressed.size(), out.data(), out.size(), &got);
  if (r != LIBDEFLATE_SUCCESS || got != out.size()) throw osmium::io_error{"failed to uncompress data"};
  return {out.data(), out.size()};
}

}  // namespace

namespace {

// The data blobs decoded on `threads` threads, at most `window` ahead of the consumer, and
// handed out in file order; an error of a blob is thrown when its turn comes.
class OrderedBlocks {
 public:
  OrderedBlocks(const std::vector<BlobRef>& blobs, int threads)
      : blobs_(blobs), window_(std::size_t(4) * threads), slots_(window_) {
    for (int t = 0; t < threads; ++t) workers_.emplace_back([this] { work(); });
  }
  ~OrderedBlocks() {
    {
      std::lock_guard lock(m_);
      stop_ = true;
    }
    space_.notify_all();
    for (auto& w : workers_) w.join();
  }
  OrderedBlocks(const OrderedBlocks&) = delete;
  OrderedBlocks& operator=(const OrderedBlocks&) = delete;

  // Data blob i (1-based: blob 0 is the header), after every earlier one.
  template <class Use>
  void take(std::size_t i, Use&& use) {
    Slot& s = slots_[i % window_];
    std::unique_lock lock(m_);
    ready_.wait(lock, [&] { return s.done; });
    if (s.error) std::rethrow_exception(s.error);
    lock.unlock();
    use(s.block);
    lock.lock();
    s.done = false;
    consumed_ = i;
    space_.notify_all();
  }

 private:
  struct Slot {
    PbfBlock block;
    std::exception_ptr error;
    bool done = false;
  };
  const std::vector<BlobRef>& blobs_;
  std::size_t window_;
  std::vector<Slot> slots_;
  std::vector<std::thread> workers_;
  std::mutex m_;
  std::condition_variable ready_, space_;
  std::size_t next_ = 1, consumed_ = 0;
  bool stop_ = false;

  void work() {
    std::unique_ptr<libdeflate_decompressor, decltype(&libdeflate_free_decompressor)> d(libdeflate_alloc_decompressor(),
                                                                                        &libdeflate_free_decompressor);
    std::vector<char> buffer;
    for (;;) {
      std::size_t i;
      {
        std::unique_lock lock(m_);
        space_.wait(lock, [&] { return stop_ || (next_ < blobs_.size() && next_ <= consumed_ + window_); });
        if (stop_) return;
        i = next_++;
      }
      Slot& s = slots_[i % window_];
      try {
        if (!d) throw std::bad_alloc();
        decode_block(inflate(blobs_[i].blob, d.get(), buffer), s.block);
      } catch (const std::exception& e) {
        s.error = std::make_exception_ptr(osmium::pbf_error{where(i, blobs_[i].offset) + ": " + e.what()});
      }
      {
        std::lock_guard lock(m_);
        s.done = true;
      }
      ready_.notify_all();
    }
  }
};

osmium::io::Header read_header(const BlobRef& b) {
  std::vector<char> buffer;
  std::unique_ptr<libdeflate_decompressor, decltype(&libdeflate_free_decompressor)> d(libdeflate_alloc_decompressor(),
                                                                                      &libdeflate_free_decompressor);
  if (!d) throw std::bad_alloc();
  const std::string_view data = inflate(b.blob, d.get(), buffer);
  try {
    return osmium::io::detail::decode_header_block(protozero::data_view{data.data(), data.size()});
  } catch (const protozero::exception& e) {
    throw osmium::pbf_error{std::string("PBF format error in the header (") + e.what() + ")"};
  }
}

}  // namespace

bool read_pbf_roads(const std::string& file, RoadHandler& h) {
  const MappedFile mapped(file);
  std::vector<BlobRef> blobs;
  try {
    blobs = index_blobs(mapped.view());
    if (blobs.empty()) return false;  // libosmium's reader says what it makes of it
  } catch (const protozero::exception& e) {
    throw osmium::pbf_error{std::string("PBF format error in a blob header (") + e.what() + ")"};
  }
  h.set_bounds(read_header(blobs.front()).box());
  h.reserve_nodes(mapped.view().size() / 8);  // dense nodes take 6-10 bytes each
  OrderedBlocks blocks(blobs, decode_threads());
  for (std::size_t i = 1; i < blobs.size(); ++i) blocks.take(i, [&h](const PbfBlock& b) { replay(b, h); });
  return true;
}

}  // namespace dgkit::map::detail
