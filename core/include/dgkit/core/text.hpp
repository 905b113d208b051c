#pragma once
// Strict text parsing helpers: every failure names what was expected.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace dgkit::text {

// Calls f(line_number, line) for every line of body (1-based numbers, "\n" separated, a
// trailing "\r" stripped; a final line without "\n" included).
template <typename F>
void for_each_line(std::string_view body, F&& f) {
  std::size_t pos = 0;
  std::int64_t n = 0;
  while (pos < body.size()) {
    std::size_t end = body.find('\n', pos);
    if (end == std::string_view::npos) end = body.size();
    std::string_view line = body.substr(pos, end - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    f(++n, line);
    pos = end + 1;
  }
}

// Splits on runs of spaces/tabs, dropping empty tokens (tolerates trailing blanks and CR).
std::vector<std::string_view> split_ws(std::string_view line);
// Splits on one delimiter, keeping empty fields.
std::vector<std::string_view> split(std::string_view line, char delim);
std::string_view trim(std::string_view s);

// Parse a whole token; return false on any trailing garbage, overflow or empty input.
bool parse_double(std::string_view token, double& out);
bool parse_int64(std::string_view token, std::int64_t& out);

// Shortest representation that reads back to the identical double (std::to_chars).
std::string format_double(double v);

// KITTI-style "YYYY-MM-DD HH:MM:SS.fffffffff" (1..9 fraction digits) to int64 ns since the
// Unix epoch, treating the clock time as UTC. Exact: no floating point involved.
bool parse_datetime_ns(std::string_view token, std::int64_t& ns);

// s made safe to print and to store in JSON: well-formed UTF-8 is kept, every other byte and
// every control character but newline and tab is written as \xNN (so binary garbage from a
// file cannot reach a terminal as escape sequences or make a JSON writer throw). Idempotent.
std::string printable(std::string_view s);
// True when printable(s) == s.
bool is_printable(std::string_view s);

// A name usable as sequence or environment label: [A-Za-z0-9_.+-]{1,128}, not "." or "..".
bool is_safe_name(std::string_view s);

}  // namespace dgkit::text
