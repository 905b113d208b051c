// read_rgb (image.hpp): the file's bytes, decode_png when it takes them, OpenCV otherwise.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "dgkit/core/error.hpp"
#include "dgkit/sample/image.hpp"

namespace dgkit::sample {

namespace {

// The whole file into buf (reused across calls: no allocation, so no page faults, per image);
// false when it cannot be opened or read.
bool read_bytes(const std::filesystem::path& file, std::vector<std::uint8_t>& buf) {
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  struct stat st {};
  bool ok = ::fstat(fd, &st) == 0 && S_ISREG(st.st_mode);
  if (ok) {
    buf.resize(std::size_t(st.st_size));
    std::size_t got = 0;
    while (got < buf.size()) {
      const ssize_t r = ::read(fd, buf.data() + got, buf.size() - got);
      if (r <= 0) break;
      got += std::size_t(r);
    }
    ok = got == buf.size();
  }
  ::close(fd);
  return ok;
}

}  // namespace

void read_ahead(const std::filesystem::path& file, std::uint64_t offset, std::uint64_t length) {
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return;
  ::posix_fadvise(fd, off_t(offset), off_t(length), POSIX_FADV_WILLNEED);
  ::close(fd);
}

void read_rgb(const std::filesystem::path& file, RgbImage& out) {
  thread_local std::vector<std::uint8_t> bytes;
  if (!read_bytes(file, bytes)) throw DataError(file.string(), 0, "cannot read the image (missing or unreadable)");
  if (decode_png(bytes.data(), bytes.size(), out)) return;
  // Everything else is the call the samples always made, so its pixels and its verdict.
  const cv::Mat bgr = cv::imread(file.string(), cv::IMREAD_COLOR);
  if (bgr.empty())
    throw DataError(file.string(), 0,
                    "cannot decode the image (truncated, damaged or not an image format OpenCV reads)");
  out.width = bgr.cols;
  out.height = bgr.rows;
  out.pixels.resize(std::size_t(bgr.cols) * bgr.rows * 3);
  cv::Mat rgb(bgr.rows, bgr.cols, CV_8UC3, out.pixels.data());
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
}

RgbImage read_rgb(const std::filesystem::path& file) {
  RgbImage img;
  read_rgb(file, img);
  return img;
}

}  // namespace dgkit::sample
