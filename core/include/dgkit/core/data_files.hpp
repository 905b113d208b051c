#pragma once
// Where the data files dgkit ships (the RobotCar SDK camera models and extrinsics, ...) are
// found at run time, for tools run from the build tree and for installed ones alike.
#include <filesystem>
#include <vector>

namespace dgkit {

// The folders searched for a shipped data file, in order:
//   1. <folder of the running executable>/../share/dgkit (an installed tool: `cmake --install`
//      and the .deb put the files there; the relative path follows GNUInstallDirs),
//   2. source_dir (the file in the source tree: tools run from the build tree),
//   3. <the configured install prefix>/share/dgkit (a program built against an installed dgkit
//      that is not installed itself).
std::vector<std::filesystem::path> data_search_path(const std::filesystem::path& source_dir);

// `relative` in the first folder of data_search_path(source_dir) where it exists; when none
// has it, the source-tree path (so the reader's "not found" message names a real candidate).
std::filesystem::path find_data(const std::filesystem::path& relative, const std::filesystem::path& source_dir);

}  // namespace dgkit
