#pragma once
// JSON input files of the readers (CARLA measurements, Bench2Drive annotations, nuScenes tables):
// plain or gzip, Python's NaN/Infinity read as null, and the typed accessors whose errors name
// the file, the record and the key.
#include <Eigen/Core>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

namespace dgkit::convert::detail {

// The bytes of a gzip file (zlib); DataError(file) when it is not a readable gzip stream
// (garbage, truncated).
std::string gunzip_file(const std::filesystem::path& file);

// Python's json writes NaN/Infinity, which JSON forbids: these become null outside strings, so
// a reader can name the key that holds one.
std::string sanitize_nonfinite(const std::string& text);

// One JSON document (.gz: gunzip_file first; NaN/Infinity read as null). DataError(file) with
// the parser's message when it is not JSON.
nlohmann::json read_json_file(const std::filesystem::path& file);

// The number at v, if it is a finite one.
bool finite_number(const nlohmann::json& v, double& out);

// A rows x cols nested array of finite numbers at v (row-major, as numpy's tolist() writes a
// matrix); false when v has another shape or type.
bool json_matrix(const nlohmann::json& v, Eigen::MatrixXd& out, int rows, int cols);

// True when R is a proper rotation (orthonormal to 1e-3, determinant +1).
bool is_rotation(const Eigen::Matrix3d& R);

}  // namespace dgkit::convert::detail
