#include "dgkit/core/error.hpp"

#include <algorithm>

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

namespace {
std::size_t field_end(const std::string& m) {
  const std::size_t eq = m.find(" = ");
  const std::size_t colon = m.find(": ");
  return std::min(eq, colon) == std::string::npos ? 0 : std::min(eq, colon);
}
}  // namespace

// what() is the message made printable (UsageError); so is rest(), which a tool prints instead.
OptionError::OptionError(const std::string& message)
    : UsageError(message),
      field_(message.substr(0, field_end(message))),
      rest_(text::printable(message.substr(field_.size()))) {}

OptionError::OptionError(std::string field, const std::string& value, const std::string& rule)
    : OptionError(field.append(" = ").append(value).append(": ").append(rule)) {}

void throw_if_invalid(const std::string& check) {
  if (!check.empty()) throw OptionError(check);
}

}  // namespace dgkit
