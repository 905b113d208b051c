#pragma once
// Atomic file output: write to "<name>.dgkit-tmp", fsync-free rename over the final name.
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace dgkit {

inline constexpr std::string_view kTempSuffix = ".dgkit-tmp";

// Writes bytes to path atomically (temporary name, then rename). Throws DataError on failure
// (disk full, permissions), leaving any previous file at path untouched.
void write_file_atomic(const std::filesystem::path& path, std::span<const std::uint8_t> bytes);
void write_file_atomic(const std::filesystem::path& path, std::string_view text);

// Appends text to path (created if missing) with one write; throws DataError naming the file
// when it cannot be opened or written in full (disk full), e.g. for a log such as metrics.jsonl.
void append_file(const std::filesystem::path& path, std::string_view text);

// Reads a whole file; throws DataError naming it.
std::string read_file(const std::filesystem::path& path);

// Removes temporary files left by a killed run below root. Returns how many were removed.
std::size_t remove_stale_temporaries(const std::filesystem::path& root);
// Removes the temporaries ("<file>.<pid>-<thread>.dgkit-tmp") of the given files only, e.g. of
// one shard's outputs while other shards write into the same folders. Returns how many.
std::size_t remove_stale_temporaries_of(const std::vector<std::filesystem::path>& files);

// True if rel is a relative path that cannot leave its root: not absolute, no "..", no empty
// or "." components, no backslashes.
bool is_contained_relative_path(std::string_view rel);

}  // namespace dgkit
