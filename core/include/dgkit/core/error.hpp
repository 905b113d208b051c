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

// A bad option value, found by a library's options check (an options struct's check()).
// Libraries never quote command-line flags: the message names the field as the struct spells
// it ("field = value: rule"; nested structs dotted, "crop.size_px"), and a tool that bound
// the field to a flag says the flag instead (tools::name_flag, tools/common/cli.hpp).
class OptionError : public UsageError {
 public:
  // message: "field = value: rule" (the field is the text before " = ", or before ": ").
  explicit OptionError(const std::string& message);
  OptionError(std::string field, const std::string& value, const std::string& rule);
  const std::string& field() const noexcept { return field_; }
  // The message after the field: " = value: rule".
  const std::string& rest() const noexcept { return rest_; }

 private:
  std::string field_;
  std::string rest_;
};

// Throws OptionError(check) when check (an options struct's check() result) is not empty.
void throw_if_invalid(const std::string& check);

// "file 'a/b.txt' line 12: " (or without the line when line <= 0).
std::string where(const std::string& file, std::int64_t line = 0);

}  // namespace dgkit
