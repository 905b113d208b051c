#include "dgkit/core/error.hpp"

#include "dgkit/core/text.hpp"

namespace dgkit {

std::string where(const std::string& file, std::int64_t line) {
  if (file.empty()) return {};
  std::string s = "file '" + file + "'";
  if (line > 0) s += " line " + std::to_string(line);
  return s + ": ";
}

DataError::DataError(std::string file, std::int64_t line, const std::string& what)
    : std::runtime_error(text::printable(where(file, line) + what)), file_(std::move(file)), line_(line) {}

UsageError::UsageError(const std::string& what) : std::runtime_error(text::printable(what)) {}
UsageError::UsageError(const char* what) : UsageError(std::string(what)) {}

}  // namespace dgkit
