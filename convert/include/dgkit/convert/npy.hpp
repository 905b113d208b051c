#pragma once
// A strict reader of NumPy .npy files (format versions 1.0, 2.0 and 3.0), for the arrays that
// comma2k19 stores without an extension. Only what the converters need: little-endian float64,
// float32 or int64, C order; every value is returned as a double.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace dgkit::convert {

struct NpyArray {
  std::string descr;                // "<f8", "<f4" or "<i8", as the header says
  std::vector<std::int64_t> shape;  // () for a scalar
  std::vector<double> values;       // row-major (C order), product(shape) values

  std::int64_t rows() const { return shape.empty() ? 1 : shape[0]; }
  // Values per row: the product of shape[1:] (1 for a 1-D array).
  std::int64_t row_size() const;
  // "(1200, 3)" as NumPy prints a shape.
  std::string shape_text() const;
};

// Reads a .npy file. Throws DataError naming the file for anything else: a bad magic string, an
// unknown version, a header that is not the dict NumPy writes ({'descr': ..., 'fortran_order':
// False, 'shape': (...)}), another dtype, Fortran order, or a body shorter or longer than the
// shape says (a truncated file).
NpyArray read_npy(const std::filesystem::path& file);

}  // namespace dgkit::convert
