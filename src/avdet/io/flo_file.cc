#include "avdet/io/flo_file.h"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include "avdet/core/error.h"
#include "avdet/io/atomic_file.h"
#include "avdet/io/input_file.h"

namespace avdet {

FlowField ReadFlo(const std::string& path) {
  std::ifstream in = OpenInputFile(path, "a Middlebury .flo file", /*binary=*/true);
  const long long file_size = InputFileSize(path);
  float magic = 0;
  int32_t w = 0, h = 0;
  in.read(reinterpret_cast<char*>(&magic), 4);
  in.read(reinterpret_cast<char*>(&w), 4);
  in.read(reinterpret_cast<char*>(&h), 4);
  if (!in || magic != 202021.25f) throw InputError(path, "byte 0", "not a Middlebury .flo file (magic 202021.25 expected)");
  if (w <= 0 || h <= 0 || w > 100000 || h > 100000) {
    throw InputError(path, "byte 4", "implausible size " + std::to_string(w) + " x " + std::to_string(h));
  }
  const long long data_bytes = static_cast<long long>(w) * h * 8;
  if (file_size >= 0 && 12 + data_bytes > file_size) {
    throw InputError(path, "byte 12", "truncated: " + std::to_string(w) + " x " + std::to_string(h) + " flow needs " +
                                          std::to_string(data_bytes) + " bytes after the header, the file has " +
                                          std::to_string(file_size - 12));
  }
  FlowField flow;
  flow.width = w;
  flow.height = h;
  flow.uv.resize(static_cast<size_t>(w) * static_cast<size_t>(h) * 2);
  in.read(reinterpret_cast<char*>(flow.uv.data()), static_cast<std::streamsize>(data_bytes));
  if (in.gcount() != static_cast<std::streamsize>(data_bytes)) {
    throw InputError(path, "byte 12", "truncated: expected " + std::to_string(data_bytes) + " bytes of flow");
  }
  return flow;
}

void WriteFlo(const std::string& path, const FlowField& flow) {
  if (flow.width <= 0 || flow.height <= 0 ||
      flow.uv.size() != static_cast<size_t>(flow.width) * static_cast<size_t>(flow.height) * 2) {
    throw std::invalid_argument("WriteFlo: uv must hold width * height pairs");
  }
  std::string bytes(12 + flow.uv.size() * 4, '\0');
  const float magic = 202021.25f;
  const int32_t w = flow.width, h = flow.height;
  std::memcpy(bytes.data(), &magic, 4);
  std::memcpy(bytes.data() + 4, &w, 4);
  std::memcpy(bytes.data() + 8, &h, 4);
  std::memcpy(bytes.data() + 12, flow.uv.data(), flow.uv.size() * 4);
  WriteFileAtomically(path, bytes);
}

}  // namespace avdet
