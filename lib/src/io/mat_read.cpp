// read_mat: the arrays of a MAT-file through libmatio (Debian libmatio-dev; v7.3 through its
// HDF5 backend), then select_mat_record (mat.cpp) picks the record.
#include <matio.h>

#include <cstring>
#include <fstream>
#include <memory>
#include <mutex>
#include <new>

#include "sdofid/io/mat.hpp"

namespace sdofid {
namespace {

// Values read from one file at most (as read_sound): 2^28 doubles, 2 GiB.
constexpr std::size_t kMaxValues = std::size_t{1} << 28;
// Structs inside structs are searched this deep ("a.b.c"); deeper ones are left out.
constexpr int kMaxStructDepth = 3;

// libmatio keeps global state (its log function, HDF5's library state): one file at a time.
std::mutex& matio_mutex() {
  static std::mutex m;
  return m;
}

// libmatio's last message (it logs instead of returning reasons); read under matio_mutex.
std::string& last_message() {
  static std::string s;
  return s;
}

void keep_message(int, char* message) { last_message() = message ? message : ""; }

void quiet_matio() {
  static std::once_flag once;
  std::call_once(once, [] { Mat_LogInitFunc("sdofid", &keep_message); });
}

struct MatClose {
  void operator()(mat_t* m) const { Mat_Close(m); }
};
struct VarFree {
  void operator()(matvar_t* v) const { Mat_VarFree(v); }
};
using MatPtr = std::unique_ptr<mat_t, MatClose>;
using VarPtr = std::unique_ptr<matvar_t, VarFree>;

std::size_t elements(const matvar_t& v) {
  std::size_t n = 1;
  for (int i = 0; i < v.rank; ++i) {
    if (v.dims[i] != 0 && n > kMaxValues / v.dims[i]) return kMaxValues + 1;
    n *= v.dims[i];
  }
  return v.rank > 0 ? n : 0;
}

std::string shape(const matvar_t& v) {
  std::string s;
  for (int i = 0; i < v.rank; ++i) s += (i ? "x" : "") + std::to_string(v.dims[i]);
  return s;
}

bool is_numeric(matio_classes c) { return c >= MAT_C_DOUBLE && c <= MAT_C_UINT64; }

// Why a variable is not a real numeric 2-D array (nullopt when it is one).
std::optional<std::string> not_numeric(const matvar_t& v) {
  switch (v.class_type) {
    case MAT_C_CHAR: return "char";
    case MAT_C_CELL: return "a cell array";
    case MAT_C_SPARSE: return "sparse";
    case MAT_C_STRUCT: return "a struct array " + shape(v);
    case MAT_C_EMPTY: return "empty";
    default: break;
  }
  if (!is_numeric(v.class_type)) return "not a numeric array";
  if (v.isComplex) return "complex";
  if (v.isLogical) return "logical";
  if (v.rank != 2) return shape(v) + ", not 2-D";
  return std::nullopt;
}

template <class T>
bool copy_as(const matvar_t& v, std::size_t n, std::vector<double>& out) {
  if (v.data_size != static_cast<int>(sizeof(T)) || !v.data || v.nbytes < n * sizeof(T)) return false;
  const T* p = static_cast<const T*>(v.data);
  out.resize(n);
  for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<double>(p[i]);
  return true;
}

// The values of a numeric variable as doubles (integer classes as stored); false when its
// data are not what its class says.
bool values_of(const matvar_t& v, std::size_t n, std::vector<double>& out) {
  switch (v.class_type) {
    case MAT_C_DOUBLE: return copy_as<double>(v, n, out);
    case MAT_C_SINGLE: return copy_as<float>(v, n, out);
    case MAT_C_INT8: return copy_as<std::int8_t>(v, n, out);
    case MAT_C_UINT8: return copy_as<std::uint8_t>(v, n, out);
    case MAT_C_INT16: return copy_as<std::int16_t>(v, n, out);
    case MAT_C_UINT16: return copy_as<std::uint16_t>(v, n, out);
    case MAT_C_INT32: return copy_as<std::int32_t>(v, n, out);
    case MAT_C_UINT32: return copy_as<std::uint32_t>(v, n, out);
    case MAT_C_INT64: return copy_as<std::int64_t>(v, n, out);
    case MAT_C_UINT64: return copy_as<std::uint64_t>(v, n, out);
    default: return false;
  }
}

struct Collected {
  std::vector<MatArray> arrays;
  std::vector<std::string> left_out;
  std::size_t values = 0;
};

Expected<bool> collect(matvar_t& v, const std::string& name, int depth, Collected& c,
                       const std::string& source);

Expected<bool> collect_struct(matvar_t& v, const std::string& name, int depth, Collected& c,
                              const std::string& source) {
  if (elements(v) != 1 || depth >= kMaxStructDepth) {
    c.left_out.push_back(name + " (" + (elements(v) != 1 ? "a struct array " + shape(v) : "nested too deep") + ")");
    return true;
  }
  const unsigned fields = Mat_VarGetNumberOfFields(&v);
  char* const* names = Mat_VarGetStructFieldnames(&v);
  for (unsigned i = 0; i < fields; ++i) {
    matvar_t* f = Mat_VarGetStructFieldByIndex(&v, i, 0);
    const std::string fname = name + "." + (names && names[i] ? names[i] : std::to_string(i + 1));
    if (!f) continue;
    auto ok = collect(*f, fname, depth + 1, c, source);
    if (!ok) return ok;
  }
  return true;
}

Expected<bool> collect(matvar_t& v, const std::string& name, int depth, Collected& c,
                       const std::string& source) {
  if (v.class_type == MAT_C_STRUCT) return collect_struct(v, name, depth, c, source);
  if (auto why = not_numeric(v)) {
    c.left_out.push_back(name + " (" + *why + ")");
    return true;
  }
  const std::size_t n = elements(v);
  if (n > kMaxValues - c.values) {
    return make_error(ErrorCode::kMalformedInput,
                      "more than 2^28 values (variable '" + name + "' is " + shape(v) + ")", source);
  }
  MatArray a{name, v.dims[0], v.dims[1], {}};
  if (n > 0 && !values_of(v, n, a.values)) {
    return make_error(ErrorCode::kMalformedInput,
                      "variable '" + name + "' cannot be read: its data do not match its class", source);
  }
  c.values += n;
  c.arrays.push_back(std::move(a));
  return true;
}

std::string version_name(mat_ft v) {
  switch (v) {
    case MAT_FT_MAT73: return "MAT-file v7.3 (HDF5)";
    case MAT_FT_MAT5: return "MAT-file v5";
    case MAT_FT_MAT4: return "MAT-file v4";
    default: return "MAT-file";
  }
}

// Why libmatio could not open a file: a v7.3 (HDF5) file this matio cannot read, or its log.
Error open_error(const std::filesystem::path& path) {
  char head[20] = {};
  std::ifstream(path, std::ios::binary).read(head, sizeof head - 1);
  std::string why = "not a MAT-file libmatio can read";
  if (std::strncmp(head, "MATLAB 7.3 MAT-file", 19) == 0) {
    why = "a MATLAB v7.3 (HDF5) MAT-file, which this libmatio cannot read (built without HDF5): "
          "save it with save -v7";
  } else if (!last_message().empty()) {
    why += " (" + last_message() + ")";
  }
  return Error{ErrorCode::kMalformedInput, why, path.string(), 0, 0};
}

Expected<Collected> read_arrays(mat_t* mat, const std::string& source) {
  Collected c;
  while (true) {
    VarPtr info(Mat_VarReadNextInfo(mat));
    if (!info) break;
    const std::string name = info->name ? info->name : "";
    if (is_numeric(info->class_type) && elements(*info) > kMaxValues - c.values) {
      return make_error(ErrorCode::kMalformedInput,
                        "more than 2^28 values (variable '" + name + "' is " + shape(*info) + ")", source);
    }
    if (info->class_type != MAT_C_STRUCT && not_numeric(*info)) {
      c.left_out.push_back(name + " (" + *not_numeric(*info) + ")");
      continue;
    }
    VarPtr v(Mat_VarRead(mat, name.c_str()));
    if (!v) {
      return make_error(ErrorCode::kMalformedInput,
                        "variable '" + name + "' cannot be read" +
                            (last_message().empty() ? "" : " (" + last_message() + ")"), source);
    }
    auto ok = collect(*v, name, 0, c, source);
    if (!ok) return std::unexpected(ok.error());
  }
  return c;
}

}  // namespace

Expected<MatRecord> read_mat(const std::filesystem::path& path, const MatOptions& options) {
  const std::string source = path.string();
  if (!std::ifstream(path, std::ios::binary)) {
    return make_error(ErrorCode::kIo, "cannot be opened for reading", source);
  }
  Collected c;
  mat_ft version = MAT_FT_UNDEFINED;
  try {
    std::lock_guard lock(matio_mutex());
    quiet_matio();
    last_message().clear();
    MatPtr mat(Mat_Open(source.c_str(), MAT_ACC_RDONLY));
    if (!mat) return std::unexpected(open_error(path));
    version = Mat_GetVersion(mat.get());
    auto arrays = read_arrays(mat.get(), source);
    if (!arrays) return std::unexpected(arrays.error());
    c = std::move(*arrays);
  } catch (const std::bad_alloc&) {
    return make_error(ErrorCode::kMalformedInput, "out of memory reading the MAT-file", source);
  }
  auto rec = select_mat_record(c.arrays, std::move(c.left_out), options, source);
  if (rec) rec->version = version_name(version);
  return rec;
}

}  // namespace sdofid
