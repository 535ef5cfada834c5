// NumPy .npy files (format 1.0) of a 2-D little-endian float32 array in C
// order, as np.save writes them: what io/npy_reader.h and np.load read.
#pragma once

#include <string>

namespace avdet {

// The bytes of a .npy file of `rows` x `cols` floats (rows * cols of them at `data`).
std::string NpyFloat32(int rows, int cols, const float* data);

}  // namespace avdet
