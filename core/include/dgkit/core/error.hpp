#pragma once
// Errors a user can act on. Every tool maps them to fixed exit codes:
//   0 success, 1 bad data (DataError), 2 bad arguments (UsageError).
#include <cstdint>
#include <stdexcept>
#include <string>

namespace dgkit {

enum class ExitCode : int { kOk = 0, kData = 1, kUsage = 2 };

// A problem with input data. Names the file and, when known, the 1-based line or record.
// Messages of both error types pass through text::printable: bytes quoted from a broken file
// are escaped (\xNN), never echoed raw.
class DataError : public std::runtime_error {
 public:
  DataError(std::string file, std::int64_t line, const std::string& what);
  explicit DataError(const std::string& what) : DataError({}, 0, what) {}
  const std::string& file() const noexcept { return file_; }
  std::int64_t line() const noexcept { return line_; }

 private:
  std::string file_;
  std::int64_t line_;
};

// A problem with the command line or options (exit code 2).
class UsageError : public std::runtime_error {
 public:
  explicit UsageError(const std::string& what);
  explicit UsageError(const char* what);
};

// "file 'a/b.txt' line 12: " (or without the line when line <= 0).
std::string where(const std::string& file, std::int64_t line = 0);

}  // namespace dgkit
