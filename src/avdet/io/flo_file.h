// Middlebury .flo optical-flow files: the float 202021.25 (magic), width
// and height as 32-bit integers, then height x width pairs (u, v) of
// little-endian float32, row by row. A size outside 1..100000 or a file
// shorter than its size needs is an InputError naming the file and the byte.
#pragma once

#include <string>
#include <vector>

namespace avdet {

struct FlowField {
  int width = 0;
  int height = 0;
  std::vector<float> uv;  // width * height pairs (u, v), row by row
};

FlowField ReadFlo(const std::string& path);

// Writes `flow` atomically (for tests and for users converting other flow
// formats); uv must hold width * height pairs.
void WriteFlo(const std::string& path, const FlowField& flow);

}  // namespace avdet
