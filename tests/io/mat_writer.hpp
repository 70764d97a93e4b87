// Test helper: MATLAB MAT-files (v5, v7.3) written with libmatio itself, for the MAT loader's
// tests and the fuzz seeds. Link the user with PkgConfig::MATIO.
#pragma once

#include <matio.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace sdofid::test {

/// One variable to write: a real 2-D array of a class, a char string, or a 1x1 struct.
struct MatVar {
  std::string name{};
  std::size_t rows = 0, cols = 0;
  std::vector<double> values{};  ///< column-major
  matio_classes cls = MAT_C_DOUBLE;
  std::string text{};            ///< for MAT_C_CHAR
  std::vector<MatVar> fields{};  ///< for MAT_C_STRUCT
  bool complex = false;          ///< written complex (imaginary part 0)
};

inline MatVar column_var(std::string name, const std::vector<double>& v) {
  return MatVar{std::move(name), v.size(), 1, v};
}
inline MatVar row_var(std::string name, const std::vector<double>& v) {
  return MatVar{std::move(name), 1, v.size(), v};
}
inline MatVar scalar_var(std::string name, double v) { return MatVar{std::move(name), 1, 1, {v}}; }
inline MatVar struct_var(std::string name, std::vector<MatVar> fields) {
  MatVar s{std::move(name), 1, 1, {}, MAT_C_STRUCT};
  s.fields = std::move(fields);
  return s;
}

namespace detail_mat {

template <class T>
matvar_t* numeric(const MatVar& v, matio_classes cls, matio_types type) {
  std::vector<T> data(v.values.begin(), v.values.end());
  std::size_t dims[2] = {v.rows, v.cols};
  if (v.complex) {
    std::vector<T> im(data.size(), T{});
    mat_complex_split_t z{data.data(), im.data()};
    return Mat_VarCreate(v.name.c_str(), cls, type, 2, dims, &z, MAT_F_COMPLEX);
  }
  return Mat_VarCreate(v.name.c_str(), cls, type, 2, dims, data.data(), 0);
}

inline matvar_t* create(const MatVar& v) {
  switch (v.cls) {
    case MAT_C_SINGLE: return numeric<float>(v, MAT_C_SINGLE, MAT_T_SINGLE);
    case MAT_C_INT16: return numeric<std::int16_t>(v, MAT_C_INT16, MAT_T_INT16);
    case MAT_C_INT32: return numeric<std::int32_t>(v, MAT_C_INT32, MAT_T_INT32);
    case MAT_C_CHAR: {
      std::size_t dims[2] = {1, v.text.size()};
      return Mat_VarCreate(v.name.c_str(), MAT_C_CHAR, MAT_T_UINT8, 2, dims,
                           const_cast<char*>(v.text.data()), 0);
    }
    case MAT_C_STRUCT: {
      std::vector<const char*> names;
      for (const MatVar& f : v.fields) names.push_back(f.name.c_str());
      std::size_t dims[2] = {1, 1};
      matvar_t* s = Mat_VarCreateStruct(v.name.c_str(), 2, dims, names.data(),
                                        static_cast<unsigned>(names.size()));
      for (const MatVar& f : v.fields) Mat_VarSetStructFieldByName(s, f.name.c_str(), 0, create(f));
      return s;
    }
    default: return numeric<double>(v, MAT_C_DOUBLE, MAT_T_DOUBLE);
  }
}

}  // namespace detail_mat

/// Writes the variables to `path` as a MAT-file of `version` (MAT_FT_MAT5 compressed with zlib,
/// or MAT_FT_MAT73); false when libmatio cannot.
inline bool write_mat(const std::filesystem::path& path, const std::vector<MatVar>& vars,
                      mat_ft version = MAT_FT_MAT5) {
  // A fixed header text (the default one holds the date): v5 files are the same bytes on every
  // run (v7.3 ones differ in HDF5's object time stamps).
  const char* header = version == MAT_FT_MAT73
                           ? "MATLAB 7.3 MAT-file, written by sdofid tests/io/mat_writer.hpp"
                           : "MATLAB 5.0 MAT-file, written by sdofid tests/io/mat_writer.hpp";
  mat_t* m = Mat_CreateVer(path.c_str(), header, version);
  if (!m) return false;
  bool ok = true;
  for (const MatVar& v : vars) {
    matvar_t* mv = detail_mat::create(v);
    ok = ok && mv && Mat_VarWrite(m, mv, version == MAT_FT_MAT5 ? MAT_COMPRESSION_ZLIB
                                                                  : MAT_COMPRESSION_NONE) == 0;
    Mat_VarFree(mv);
  }
  Mat_Close(m);
  return ok;
}

}  // namespace sdofid::test
