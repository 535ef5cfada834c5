#include "avdet/baselines/heatmap.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>
#include <stdexcept>

#include "avdet/baselines/components.h"
#include "avdet/core/error.h"
#include "avdet/io/image_decode.h"
#include "avdet/io/image_keys.h"
#include "avdet/io/input_file.h"
#include "avdet/io/npy_reader.h"

namespace avdet::baselines {

namespace {

using HeatmapParameter = Parameter<HeatmapOptions>;
using T = ParameterType;
constexpr HeatmapParameter kHeatmapParameters[] = {
    {{"threshold", T::kReal, 0, 1, false, "", "heatmap value a pixel needs (the paper clips at 0.5)"},
     &HeatmapOptions::threshold},
    {{"min_area", T::kInteger, 1, 1e9, false, "pixels", "smallest region kept, at image resolution"},
     &HeatmapOptions::min_area},
};

}  // namespace

std::span<const Parameter<HeatmapOptions>> HeatmapOptions::ParameterTable() { return kHeatmapParameters; }

bool HeatmapOptions::IsValid(std::string* error) const {
  if (dir.empty()) return Invalid(error, "the heatmap baseline needs --heatmaps DIR");
  for (const BoundParameter& p : Bind(ParameterTable(), *this)) {
    if (std::string problem = CheckParameter(p); !problem.empty()) return Invalid(error, "heatmap " + problem);
  }
  return true;
}

cv::Mat HeatmapValues(const cv::Mat& raw, const std::string& file, const std::string& position) {
  cv::Mat out;
  switch (raw.depth()) {
    case CV_8U: raw.convertTo(out, CV_32F, 1.0 / 255); break;
    case CV_16U: raw.convertTo(out, CV_32F, 1.0 / 65535); break;
    case CV_32F:
    case CV_64F: raw.convertTo(out, CV_32F); break;
    default: throw InputError(file, position, "unsupported heatmap sample type");
  }
  if (!cv::checkRange(out)) throw InputError(file, position, "the heatmap holds NaN or infinite values");
  return out;
}

cv::Mat ReadNpyHeatmap(const std::string& path) {
  const NpyArray array = ReadNpy(path);
  int type = CV_32F;
  switch (array.dtype) {
    case NpyType::kFloat32: type = CV_32F; break;
    case NpyType::kFloat64: type = CV_64F; break;
    case NpyType::kUint8: type = CV_8U; break;
    case NpyType::kUint16: type = CV_16U; break;
  }
  const cv::Mat raw(array.rows, array.cols, type, const_cast<unsigned char*>(array.data.data()));
  return HeatmapValues(raw, path, "data");
}

cv::Mat ReadHeatmap(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".npy") return ReadNpyHeatmap(path);
  const cv::Mat raw = DecodeImage(path, ImageDecodeMode::kUnchanged, kMaxHeatmapPixels);
  if (raw.channels() != 1) throw InputError(path, "", "expected a single-channel heatmap, found " + std::to_string(raw.channels()) + " channels");
  return HeatmapValues(raw, path, "");
}

std::string FindHeatmap(const std::string& dir, const std::string& key) {
  const std::string base = PathInside(dir, key, {}, dir, "image \"" + PrintableText(key.substr(0, 200)) + "\"");
  for (const char* ext : {".npy", ".png", ".tiff", ".tif"}) {
    const std::string p = base + ext;
    std::error_code ec;
    if (std::filesystem::is_regular_file(p, ec)) return p;
  }
  throw InputError(base, "", "no heatmap (.npy, .png, .tiff) for this frame");
}

std::vector<Detection> HeatmapBoxes(const cv::Mat& heatmap, cv::Size image_size, const HeatmapOptions& options) {
  // The image size comes from a header or an index: bounded before the
  // scaled heatmap is allocated.
  if (const std::string problem = ImagePixelsProblem(image_size.width, image_size.height); !problem.empty()) {
    throw std::invalid_argument("the image a heatmap is scaled to " + problem);
  }
  cv::Mat scaled;
  if (heatmap.size() == image_size) scaled = heatmap;
  else cv::resize(heatmap, scaled, image_size, 0, 0, cv::INTER_LINEAR);
  cv::Mat mask;
  cv::compare(scaled, options.threshold, mask, cv::CMP_GE);
  return ComponentsToBoxes(mask, scaled, options.min_area, ComponentScore::kMax);
}

}  // namespace avdet::baselines
