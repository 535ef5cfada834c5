#include "avdet/io/npy_writer.h"

#include <bit>
#include <cstring>
#include <stdexcept>

namespace avdet {

std::string NpyFloat32(int rows, int cols, const float* data) {
  static_assert(std::endian::native == std::endian::little, "the .npy writer assumes a little-endian host");
  if (rows < 0 || cols < 0) throw std::invalid_argument("a .npy array of negative shape");
  std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': (" + std::to_string(rows) + ", " +
                       std::to_string(cols) + "), }";
  // Magic (6) + version (2) + length (2) + header + '\n', padded with spaces to a multiple of 64.
  const size_t unpadded = 10 + header.size() + 1;
  header.append((64 - unpadded % 64) % 64, ' ');
  header += '\n';
  std::string out("\x93NUMPY\x01\x00", 8);
  out += static_cast<char>(header.size() & 0xff);
  out += static_cast<char>((header.size() >> 8) & 0xff);
  out += header;
  const size_t bytes = static_cast<size_t>(rows) * static_cast<size_t>(cols) * sizeof(float);
  const size_t at = out.size();
  out.resize(at + bytes);
  if (bytes > 0) std::memcpy(out.data() + at, data, bytes);
  return out;
}

}  // namespace avdet
