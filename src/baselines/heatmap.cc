#include "avdet/baselines/heatmap.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>

#include "avdet/baselines/components.h"
#include "avdet/core/error.h"
#include "avdet/io/image_decode.h"
#include "avdet/io/input_file.h"

namespace avdet::baselines {

namespace {

using P = Parameter<HeatmapOptions>;
using T = ParameterType;
constexpr P kParameters[] = {
    {{"threshold", T::kReal, 0, 1, false, "", "heatmap value a pixel needs (the paper clips at 0.5)"},
     &HeatmapOptions::threshold},
    {{"min_area", T::kInteger, 1, 1e9, false, "pixels", "smallest region kept, at image resolution"},
     &HeatmapOptions::min_area},
};

}  // namespace

std::span<const Parameter<HeatmapOptions>> HeatmapOptions::ParameterTable() { return kParameters; }

bool HeatmapOptions::IsValid(std::string* error) const {
  if (dir.empty()) return Invalid(error, "the heatmap baseline needs --heatmaps DIR");
  for (const BoundParameter& p : Bind(ParameterTable(), *this)) {
    if (std::string problem = CheckParameter(p); !problem.empty()) return Invalid(error, "heatmap " + problem);
  }
  return true;
}

cv::Mat ReadNpy(const std::string& path) {
  std::ifstream in = OpenInputFile(path, "a NumPy .npy heatmap", /*binary=*/true);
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
  static const std::regex kDescr("'descr'\\s*:\\s*'([<>|=]?)([a-z])(\\d+)'");
  static const std::regex kFortran("'fortran_order'\\s*:\\s*True");
  static const std::regex kShape("'shape'\\s*:\\s*\\(\\s*(\\d+)\\s*,\\s*(\\d+)\\s*,?\\s*\\)");
  if (!std::regex_search(header, m, kDescr)) {
    throw InputError(path, "header", "no 'descr' in the header");
  }
  const std::string order = m[1], kind = m[2];
  const std::string size_text = m[3];
  const int size = size_text.size() > 2 ? 0 : std::stoi(size_text);  // 0: unsupported
  if (order == ">") throw InputError(path, "header", "big-endian arrays are not supported");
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
  int type;
  double scale = 1.0;
  if (kind == "f" && size == 4) type = CV_32F;
  else if (kind == "f" && size == 8) type = CV_64F;
  else if (kind == "u" && size == 1) type = CV_8U, scale = 1.0 / 255;
  else if (kind == "u" && size == 2) type = CV_16U, scale = 1.0 / 65535;
  else throw InputError(path, "header", "unsupported dtype " + kind + std::to_string(size) + " (float32/64, uint8/16 expected)");
  if (rows <= 0 || cols <= 0) throw InputError(path, "header", "empty array");
  const long long data_bytes = static_cast<long long>(rows) * cols * size;
  if (file_size >= 0 && header_start + static_cast<long long>(header_len) + data_bytes > file_size) {
    throw InputError(path, "data", "truncated: the shape (" + rows_text + ", " + cols_text + ") needs " +
                                       std::to_string(data_bytes) + " bytes of data, the file has " +
                                       std::to_string(file_size - header_start - static_cast<long long>(header_len)));
  }
  cv::Mat raw(rows, cols, type);
  in.read(reinterpret_cast<char*>(raw.data), static_cast<std::streamsize>(raw.total() * raw.elemSize()));
  if (in.gcount() != static_cast<std::streamsize>(raw.total() * raw.elemSize())) {
    throw InputError(path, "data", "truncated: expected " + std::to_string(raw.total() * raw.elemSize()) + " bytes");
  }
  cv::Mat out;
  raw.convertTo(out, CV_32F, scale);
  if (!cv::checkRange(out)) throw InputError(path, "data", "the heatmap holds NaN or infinite values");
  return out;
}

cv::Mat ReadHeatmap(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".npy") return ReadNpy(path);
  const cv::Mat raw = DecodeImage(path, ImageDecodeMode::kUnchanged, kMaxHeatmapPixels);
  if (raw.channels() != 1) throw InputError(path, "", "expected a single-channel heatmap, found " + std::to_string(raw.channels()) + " channels");
  cv::Mat out;
  switch (raw.depth()) {
    case CV_8U: raw.convertTo(out, CV_32F, 1.0 / 255); break;
    case CV_16U: raw.convertTo(out, CV_32F, 1.0 / 65535); break;
    case CV_32F:
    case CV_64F: raw.convertTo(out, CV_32F); break;
    default: throw InputError(path, "", "unsupported heatmap sample type");
  }
  if (cv::checkRange(out) == false) throw InputError(path, "", "the heatmap holds NaN or infinite values");
  return out;
}

std::string FindHeatmap(const std::string& dir, const std::string& key) {
  for (const char* ext : {".npy", ".png", ".tiff", ".tif"}) {
    const std::filesystem::path p = std::filesystem::path(dir) / (key + ext);
    std::error_code ec;
    if (std::filesystem::is_regular_file(p, ec)) return p.string();
  }
  throw InputError((std::filesystem::path(dir) / key).string(), "", "no heatmap (.npy, .png, .tiff) for this frame");
}

std::vector<Detection> HeatmapBoxes(const cv::Mat& heatmap, cv::Size image_size, const HeatmapOptions& options) {
  cv::Mat scaled;
  if (heatmap.size() == image_size) scaled = heatmap;
  else cv::resize(heatmap, scaled, image_size, 0, 0, cv::INTER_LINEAR);
  cv::Mat mask;
  cv::compare(scaled, options.threshold, mask, cv::CMP_GE);
  return ComponentsToBoxes(mask, scaled, options.min_area, ComponentScore::kMax);
}

}  // namespace avdet::baselines
