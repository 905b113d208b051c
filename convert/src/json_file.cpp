#include "json_file.hpp"

#include <zlib.h>

#include <Eigen/LU>

#include <cmath>
#include <cstring>

#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace dgkit::convert::detail {

std::string gunzip_file(const fs::path& file) {
  gzFile g = gzopen(file.string().c_str(), "rb");
  if (!g) throw DataError(file.string(), 0, "cannot open");
  std::string out;
  char buf[1 << 15];
  int n;
  while ((n = gzread(g, buf, sizeof buf)) > 0) out.append(buf, static_cast<std::size_t>(n));
  int err = 0;
  const char* msg = gzerror(g, &err);
  const std::string m = msg ? msg : "";
  gzclose(g);
  if (n < 0 || (err != Z_OK && err != Z_STREAM_END))
    throw DataError(file.string(), 0, "not a readable gzip file: " + m);
  return out;
}

std::string sanitize_nonfinite(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  bool in_str = false;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (in_str) {
      out += c;
      if (c == '\\' && i + 1 < s.size())
        out += s[++i];
      else if (c == '"')
        in_str = false;
      continue;
    }
    if (c == '"') in_str = true;
    const auto word = [&](const char* w) { return s.compare(i, std::strlen(w), w) == 0; };
    std::size_t skip = 0;
    if (word("NaN"))
      skip = 3;
    else if (word("-Infinity"))
      skip = 9;
    else if (word("Infinity"))
      skip = 8;
    if (skip > 0) {
      out += "null";
      i += skip - 1;
      continue;
    }
    out += c;
  }
  return out;
}

json read_json_file(const fs::path& f) {
  const std::string text = f.extension() == ".gz" ? gunzip_file(f) : read_file(f);
  try {
    return json::parse(sanitize_nonfinite(text));
  } catch (const json::exception& e) {  // parse_error, or out_of_range for a number like 1e999
    throw DataError(f.string(), 0, std::string("not valid JSON: ") + e.what());
  }
}

bool finite_number(const json& v, double& out) {
  if (!v.is_number()) return false;
  out = v.get<double>();
  return std::isfinite(out);
}

bool json_matrix(const json& v, Eigen::MatrixXd& out, int rows, int cols) {
  if (!v.is_array() || v.size() != static_cast<std::size_t>(rows)) return false;
  out.resize(rows, cols);
  for (int r = 0; r < rows; ++r) {
    const json& row = v[static_cast<std::size_t>(r)];
    if (!row.is_array() || row.size() != static_cast<std::size_t>(cols)) return false;
    for (int c = 0; c < cols; ++c)
      if (!finite_number(row[static_cast<std::size_t>(c)], out(r, c))) return false;
  }
  return true;
}

bool is_rotation(const Eigen::Matrix3d& R) {
  return (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() <= 1e-3 && R.determinant() > 0;
}

}  // namespace dgkit::convert::detail
