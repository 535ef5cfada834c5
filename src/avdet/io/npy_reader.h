// NumPy .npy files holding a 2-D array, as np.save writes them (format
// versions 1.0, 2.0 and 3.0): little-endian float32, float64, uint8 or uint16
// in C order. The header is checked before the data is read: a 'descr' of
// another type, Fortran order, a shape other than (H, W), a header past
// NumPy's 10,000-byte limit, or a shape that needs more bytes than the file
// holds, or more than kMaxImagePixels (core/dataset.h) elements, is an
// InputError naming the file and the place ("header", "byte 8"); a dtype
// it does not read is named with what it holds ("'<U5', Unicode strings").
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace avdet {

enum class NpyType { kFloat32, kFloat64, kUint8, kUint16 };

struct NpyArray {
  int rows = 0;
  int cols = 0;
  NpyType dtype = NpyType::kFloat32;
  std::vector<unsigned char> data;  // rows * cols samples, C order, little-endian
};

NpyArray ReadNpy(const std::string& path);

}  // namespace avdet
