#include "avdet/io/npy_reader.h"

#include <cstring>
#include <fstream>
#include <regex>

#include "avdet/core/dataset.h"
#include "avdet/core/error.h"
#include "avdet/io/input_file.h"

namespace avdet {
namespace {

// What NumPy's type letter `kind` holds, for a message.
const char* NpyKindName(char kind) {
  switch (kind) {
    case 'b': return "booleans";
    case 'i': return "signed integers";
    case 'u': return "unsigned integers";
    case 'f': return "floating-point numbers";
    case 'c': return "complex numbers";
    case 'U': return "Unicode strings";
    case 'S': case 'a': return "byte strings";
    case 'O': return "Python objects";
    case 'V': return "raw or structured records";
    case 'M': return "dates";
    case 'm': return "time differences";
    default: return "an unknown kind";
  }
}

constexpr const char* kNpyExpected = "expected float32, float64, uint8 or uint16 ('<f4', '<f8', '|u1', '<u2')";

}  // namespace

NpyArray ReadNpy(const std::string& path) {
  std::ifstream in = OpenInputFile(path, "a NumPy .npy array", /*binary=*/true);
  const long long file_size = InputFileSize(path);
  char magic[8];
  in.read(magic, 8);
  if (!in || std::memcmp(magic, "\x93NUMPY", 6) != 0) throw InputError(path, "byte 0", "not a NumPy .npy file");
  const int major = static_cast<unsigned char>(magic[6]);
  uint32_t header_len = 0;
  if (major == 1) {
    uint16_t n = 0;
    in.read(reinterpret_cast<char*>(&n), 2);
    header_len = n;
  } else if (major == 2 || major == 3) {
    in.read(reinterpret_cast<char*>(&header_len), 4);
  } else {
    throw InputError(path, "byte 6", "unsupported .npy version " + std::to_string(major));
  }
  if (!in) throw InputError(path, "byte 8", "truncated header length");
  const long long header_start = major == 1 ? 10 : 12;
  if (file_size >= 0 && header_start + static_cast<long long>(header_len) > file_size) {
    throw InputError(path, "byte 8", "the header length " + std::to_string(header_len) + " passes the end of the file (" +
                                         std::to_string(file_size) + " bytes)");
  }
  // NumPy itself refuses headers past 10000 bytes (max_header_size).
  if (header_len > 10000) {
    throw InputError(path, "byte 8", "header of " + std::to_string(header_len) + " bytes; NumPy writes at most 10000");
  }
  std::string header(header_len, '\0');
  in.read(header.data(), header_len);
  if (!in) throw InputError(path, "header", "truncated header");
  std::smatch m;
  // The dtype: a string such as '<f4' ('descr' is NumPy's dtype.descr; a
  // list for a structured dtype).
  static const std::regex kDescrKey("'descr'\\s*:\\s*");
  static const std::regex kDescr("'descr'\\s*:\\s*'([^']*)'");
  static const std::regex kSimple("([<>|=]?)([a-zA-Z])(\\d*)");
  static const std::regex kFortran("'fortran_order'\\s*:\\s*True");
  static const std::regex kShape("'shape'\\s*:\\s*\\(\\s*(\\d+)\\s*,\\s*(\\d+)\\s*,?\\s*\\)");
  if (!std::regex_search(header, kDescrKey)) {
    throw InputError(path, "header", "no 'descr' (the dtype) in the header; " + std::string(kNpyExpected));
  }
  if (!std::regex_search(header, m, kDescr)) {
    throw InputError(path, "header", "a structured dtype (fields); " + std::string(kNpyExpected));
  }
  const std::string descr = m[1];
  if (!std::regex_match(descr, m, kSimple)) {
    throw InputError(path, "header", "unsupported dtype '" + PrintableText(descr, 40) + "'; " + kNpyExpected);
  }
  const std::string order = m[1], kind = m[2];
  const std::string size_text = m[3].length() > 0 ? std::string(m[3]) : "0";
  const int size = size_text.size() > 2 ? 0 : std::stoi(size_text);  // 0: unsupported (or none, '|O')
  if (order == ">") throw InputError(path, "header", "big-endian arrays are not supported");
  // The dtype before the shape: an array of strings is named as such.
  NpyArray array;
  if (kind == "f" && size == 4) array.dtype = NpyType::kFloat32;
  else if (kind == "f" && size == 8) array.dtype = NpyType::kFloat64;
  else if (kind == "u" && size == 1) array.dtype = NpyType::kUint8;
  else if (kind == "u" && size == 2) array.dtype = NpyType::kUint16;
  else {
    throw InputError(path, "header", "unsupported dtype " + kind + std::to_string(size) + " ('" + PrintableText(descr, 40) +
                                         "', " + NpyKindName(kind[0]) + "); " + kNpyExpected);
  }
  if (std::regex_search(header, kFortran)) {
    throw InputError(path, "header", "Fortran-order arrays are not supported; save with C order");
  }
  if (!std::regex_search(header, m, kShape)) {
    throw InputError(path, "header", "expected a 2-D array (shape (H, W))");
  }
  // Dimensions beyond 9 digits are refused before they can overflow.
  const std::string rows_text = m[1], cols_text = m[2];
  if (rows_text.size() > 9 || cols_text.size() > 9) {
    throw InputError(path, "header", "implausible shape (" + rows_text + ", " + cols_text + ")");
  }
  const int rows = std::stoi(rows_text), cols = std::stoi(cols_text);
  if (rows <= 0 || cols <= 0) throw InputError(path, "header", "empty array");
  const long long data_bytes = static_cast<long long>(rows) * cols * size;
  if (file_size >= 0 && header_start + static_cast<long long>(header_len) + data_bytes > file_size) {
    throw InputError(path, "data", "truncated: the shape (" + rows_text + ", " + cols_text + ") needs " +
                                       std::to_string(data_bytes) + " bytes of data, the file has " +
                                       std::to_string(file_size - header_start - static_cast<long long>(header_len)));
  }
  // A heatmap as any image: the 64 MP rule, before the data is allocated.
  if (const std::string problem = ImagePixelsProblem(cols, rows); !problem.empty()) {
    throw InputError(path, "header", "the shape (" + rows_text + ", " + cols_text + ") " + problem);
  }
  array.rows = rows;
  array.cols = cols;
  array.data.resize(static_cast<size_t>(data_bytes));
  in.read(reinterpret_cast<char*>(array.data.data()), static_cast<std::streamsize>(array.data.size()));
  if (in.gcount() != static_cast<std::streamsize>(array.data.size())) {
    throw InputError(path, "data", "truncated: expected " + std::to_string(array.data.size()) + " bytes");
  }
  return array;
}

}  // namespace avdet
