// The .npy reader (dgkit/convert/npy.hpp): magic, version, the header dict as NumPy writes it
// (numpy/lib/format.py: a Python dict literal padded with spaces and ending in a newline), and
// the body checked against the shape.
#include "dgkit/convert/npy.hpp"

#include <cctype>
#include <cstring>
#include <limits>
#include <map>

#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"

namespace fs = std::filesystem;

namespace dgkit::convert {

std::int64_t NpyArray::row_size() const {
  std::int64_t n = 1;
  for (std::size_t i = 1; i < shape.size(); ++i) n *= shape[i];
  return n;
}

std::string NpyArray::shape_text() const {
  std::string s = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
  return s + (shape.size() == 1 ? ",)" : ")");
}

namespace {

// One value of the header dict: a quoted string, True/False, or a tuple of integers.
struct HeaderValue {
  enum Kind { kString, kBool, kTuple } kind = kString;
  std::string text;
  bool flag = false;
  std::vector<std::int64_t> ints;
};

class HeaderParser {
 public:
  HeaderParser(std::string_view s, const fs::path& file) : s_(s), file_(file) {}

  std::map<std::string, HeaderValue> dict() {
    std::map<std::string, HeaderValue> d;
    expect('{');
    while (!peek('}')) {
      const std::string key = quoted();
      expect(':');
      d[key] = value();
      if (!peek('}')) expect(',');
    }
    expect('}');
    skip_space();
    if (pos_ != s_.size()) fail("text after the closing '}'");
    return d;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw DataError(file_.string(), 0, "not a .npy header dict at character " + std::to_string(pos_) + ": " + what);
  }
  void skip_space() {
    while (pos_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[pos_]))) ++pos_;
  }
  bool peek(char c) {
    skip_space();
    return pos_ < s_.size() && s_[pos_] == c;
  }
  void expect(char c) {
    if (!peek(c)) fail(std::string("expected '") + c + "'");
    ++pos_;
  }
  std::string quoted() {
    skip_space();
    if (pos_ >= s_.size() || (s_[pos_] != '\'' && s_[pos_] != '"')) fail("expected a quoted key or string");
    const char q = s_[pos_++];
    const std::size_t end = s_.find(q, pos_);
    if (end == std::string_view::npos) fail("unterminated string");
    std::string out(s_.substr(pos_, end - pos_));
    pos_ = end + 1;
    return out;
  }
  std::int64_t integer() {
    skip_space();
    std::int64_t v = 0;
    const std::size_t start = pos_;
    while (pos_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[pos_]))) {
      if (v > (std::numeric_limits<std::int64_t>::max() - 9) / 10) fail("dimension too large");
      v = v * 10 + (s_[pos_++] - '0');
    }
    if (pos_ == start) fail("expected a dimension (a non-negative integer)");
    if (pos_ < s_.size() && s_[pos_] == 'L') ++pos_;  // Python 2 longs
    return v;
  }
  HeaderValue value() {
    HeaderValue v;
    skip_space();
    if (s_.substr(pos_, 4) == "True" || s_.substr(pos_, 5) == "False") {
      v.kind = HeaderValue::kBool;
      v.flag = s_[pos_] == 'T';
      pos_ += v.flag ? 4 : 5;
    } else if (peek('(')) {
      v.kind = HeaderValue::kTuple;
      ++pos_;
      while (!peek(')')) {
        v.ints.push_back(integer());
        if (!peek(')')) expect(',');
      }
      ++pos_;
    } else {
      v.text = quoted();
    }
    return v;
  }

  std::string_view s_;
  const fs::path& file_;
  std::size_t pos_ = 0;
};

// Item size of a supported dtype, or 0.
std::size_t item_size(const std::string& descr) {
  if (descr == "<f8" || descr == "<i8") return 8;
  if (descr == "<f4") return 4;
  return 0;
}

double value_at(const char* p, const std::string& descr) {
  if (descr == "<f8") {
    double d;
    std::memcpy(&d, p, 8);
    return d;
  }
  if (descr == "<f4") {
    float f;
    std::memcpy(&f, p, 4);
    return f;
  }
  std::int64_t i;
  std::memcpy(&i, p, 8);
  return static_cast<double>(i);
}

}  // namespace

NpyArray read_npy(const fs::path& file) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) throw DataError(file.string(), 0, "missing file (expected a NumPy .npy array)");
  const std::string body = read_file(file);
  const auto bad = [&](const std::string& what) { return DataError(file.string(), 0, what); };
  if (body.size() < 10 || body.compare(0, 6, "\x93NUMPY") != 0)
    throw bad("not a NumPy .npy file (no \\x93NUMPY magic string; " + std::to_string(body.size()) + " bytes)");
  const int major = static_cast<unsigned char>(body[6]), minor = static_cast<unsigned char>(body[7]);
  if (major < 1 || major > 3 || minor != 0)
    throw bad(".npy format version " + std::to_string(major) + "." + std::to_string(minor) +
              " (expected 1.0, 2.0 or 3.0)");
  std::size_t header_len = 0, header_at = 10;
  if (major == 1) {
    header_len = static_cast<unsigned char>(body[8]) | static_cast<std::size_t>(static_cast<unsigned char>(body[9]))
                                                           << 8;
  } else {
    if (body.size() < 12) throw bad("truncated .npy header");
    for (int i = 3; i >= 0; --i) header_len = header_len << 8 | static_cast<unsigned char>(body[8 + i]);
    header_at = 12;
  }
  if (header_at + header_len > body.size())
    throw bad("truncated .npy header: " + std::to_string(header_len) + " bytes announced, " +
              std::to_string(body.size() - header_at) + " present");
  auto dict = HeaderParser(std::string_view(body).substr(header_at, header_len), file).dict();
  const auto key = [&](const char* k, HeaderValue::Kind kind) -> const HeaderValue& {
    const auto it = dict.find(k);
    if (it == dict.end() || it->second.kind != kind)
      throw bad(std::string(".npy header: key '") + k + "' missing or of the wrong type");
    return it->second;
  };
  NpyArray a;
  a.descr = key("descr", HeaderValue::kString).text;
  if (key("fortran_order", HeaderValue::kBool).flag)
    throw bad(".npy array in Fortran order (expected C order, fortran_order False)");
  a.shape = key("shape", HeaderValue::kTuple).ints;
  const std::size_t size = item_size(a.descr);
  if (size == 0) throw bad(".npy dtype '" + a.descr + "' (expected '<f8', '<f4' or '<i8')");
  std::size_t n = 1;
  for (const std::int64_t d : a.shape) {
    if (d != 0 && n > std::numeric_limits<std::size_t>::max() / 16 / static_cast<std::size_t>(d))
      throw bad(".npy shape " + a.shape_text() + " is too large");
    n *= static_cast<std::size_t>(d);
  }
  const std::size_t data_at = header_at + header_len, have = body.size() - data_at;
  if (have != n * size)
    throw bad(std::string(have < n * size ? "truncated" : "trailing bytes") + ": shape " + a.shape_text() + " of " +
              a.descr + " needs " + std::to_string(n * size) + " bytes after the header, found " +
              std::to_string(have));
  a.values.resize(n);
  for (std::size_t i = 0; i < n; ++i) a.values[i] = value_at(body.data() + data_at + i * size, a.descr);
  return a;
}

}  // namespace dgkit::convert
