#include "dgkit/core/fs.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include "dgkit/core/error.hpp"

namespace fs = std::filesystem;

namespace dgkit {

void write_file_atomic(const fs::path& path, std::span<const std::uint8_t> bytes) {
  std::ostringstream tid;
  tid << std::this_thread::get_id();
  fs::path tmp = path;
  tmp += "." + std::to_string(::getpid()) + "-" + tid.str() + std::string(kTempSuffix);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw DataError(path.string(), 0, std::string("cannot create file: ") + std::strerror(errno));
  std::size_t off = 0;
  while (off < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + off, bytes.size() - off);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      throw DataError(path.string(), 0, std::string("write failed: ") + std::strerror(err));
    }
    off += static_cast<std::size_t>(n);
  }
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw DataError(path.string(), 0, std::string("write failed: ") + std::strerror(err));
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw DataError(path.string(), 0, std::string("cannot rename into place: ") + std::strerror(err));
  }
}

void write_file_atomic(const fs::path& path, std::string_view text) {
  write_file_atomic(path,
                    std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
}

void append_file(const fs::path& path, std::string_view text) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) throw DataError(path.string(), 0, std::string("cannot open for appending: ") + std::strerror(errno));
  std::size_t off = 0;
  while (off < text.size()) {
    const ssize_t n = ::write(fd, text.data() + off, text.size() - off);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = n < 0 ? errno : ENOSPC;
      ::close(fd);
      throw DataError(path.string(), 0, std::string("write failed: ") + std::strerror(err));
    }
    off += static_cast<std::size_t>(n);
  }
  if (::close(fd) != 0) throw DataError(path.string(), 0, std::string("write failed: ") + std::strerror(errno));
}

std::string read_file(const fs::path& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw DataError(path.string(), 0, "is a folder, expected a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw DataError(path.string(), 0, "cannot open file for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw DataError(path.string(), 0, "read error");
  return std::move(ss).str();
}

std::size_t remove_stale_temporaries(const fs::path& root) {
  std::size_t n = 0;
  std::error_code ec;
  if (!fs::is_directory(root, ec)) return 0;
  for (auto it = fs::recursive_directory_iterator(root, ec); !ec && it != fs::end(it); it.increment(ec)) {
    if (it->is_regular_file(ec) && it->path().filename().string().ends_with(kTempSuffix)) {
      if (fs::remove(it->path(), ec)) ++n;
    }
  }
  return n;
}

std::size_t remove_stale_temporaries_of(const std::vector<fs::path>& files) {
  std::map<fs::path, std::set<std::string>> by_dir;
  for (const auto& f : files) by_dir[f.parent_path()].insert(f.filename().string());
  std::size_t n = 0;
  std::error_code ec;
  for (const auto& [dir, names] : by_dir) {
    for (auto it = fs::directory_iterator(dir, ec); !ec && it != fs::end(it); it.increment(ec)) {
      const std::string fn = it->path().filename().string();
      if (!fn.ends_with(kTempSuffix)) continue;
      const std::string stem = fn.substr(0, fn.size() - kTempSuffix.size());  // <file>.<pid>-<tid>
      const auto dot = stem.rfind('.');
      if (!names.count(stem) && (dot == std::string::npos || !names.count(stem.substr(0, dot)))) continue;
      std::error_code rm;
      if (fs::remove(it->path(), rm)) ++n;
    }
    ec.clear();
  }
  return n;
}

bool is_contained_relative_path(std::string_view rel) {
  if (rel.empty() || rel.front() == '/' || rel.find('\\') != std::string_view::npos) return false;
  std::size_t start = 0;
  while (start <= rel.size()) {
    std::size_t end = rel.find('/', start);
    if (end == std::string_view::npos) end = rel.size();
    const std::string_view part = rel.substr(start, end - start);
    if (part.empty() || part == "." || part == "..") return false;
    start = end + 1;
  }
  return true;
}

}  // namespace dgkit
