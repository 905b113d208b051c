#include "dgkit/core/data_files.hpp"

#include <system_error>

namespace fs = std::filesystem;

namespace dgkit {

std::vector<fs::path> data_search_path(const fs::path& source_dir) {
  std::vector<fs::path> dirs;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) dirs.push_back((exe.parent_path() / DGKIT_BINDIR_TO_DATADIR).lexically_normal());
  dirs.push_back(source_dir);
  dirs.emplace_back(DGKIT_INSTALL_DATADIR);
  return dirs;
}

fs::path find_data(const fs::path& relative, const fs::path& source_dir) {
  std::error_code ec;
  for (const fs::path& d : data_search_path(source_dir))
    if (fs::exists(d / relative, ec)) return d / relative;
  return source_dir / relative;
}

}  // namespace dgkit
