// AV-Det's post-processing (Sec. III-C): a heatmap per image, scaled to the
// image's size, clipped at a threshold (0.5), connected regions to boxes,
// each scored by its region's maximum.
//
// Heatmaps: 8-bit PNG (values / 255), 16-bit PNG (values / 65535), float
// TIFF (as stored), or NumPy .npy (2-D, float32/float64/uint8/uint16,
// C order; integers scaled like the PNGs), at any resolution. The file of
// frame <key> is <dir>/<key>.{npy,png,tiff,tif}, inside <dir>.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "avdet/core/box.h"
#include "avdet/core/dataset.h"
#include "avdet/core/parameters.h"

namespace avdet::baselines {

struct HeatmapOptions {
  std::string dir;
  double threshold = 0.5;
  int min_area = 1;  // pixels at image resolution; the paper filters nothing

  // The numeric fields, for --set and `avdet tune` (core/parameters.h).
  static std::span<const Parameter<HeatmapOptions>> ParameterTable();
  // A directory, and the table's ranges.
  bool IsValid(std::string* error) const;
};

// The most pixels a PNG or TIFF heatmap may have (checked from the PNG
// header before decoding; .npy data is bounded by the file's size).
inline constexpr int64_t kMaxHeatmapPixels = kMaxImagePixels;  // core/dataset.h

// A heatmap's samples as CV_32F (8- and 16-bit values scaled by 1/255 and
// 1/65535, floats as they are), the one conversion and check of every
// heatmap read (files, the Python module's arrays): throws
// InputError(file, position) for another sample type or a NaN or infinite
// value.
cv::Mat HeatmapValues(const cv::Mat& raw, const std::string& file, const std::string& position);

// A heatmap as CV_32F; throws InputError naming the file when it is
// unreadable, not 2-D, or of an unsupported type.
cv::Mat ReadHeatmap(const std::string& path);
// A .npy heatmap (io/npy_reader.h) as CV_32F, integers scaled like the PNGs.
cv::Mat ReadNpyHeatmap(const std::string& path);

// The heatmap file for `key` in `dir`, or throws InputError: also for a key
// that would name a file outside `dir` (PathInside, io/image_keys.h: an
// absolute key, a ".." component, a COCO file_name "../x.jpg").
std::string FindHeatmap(const std::string& dir, const std::string& key);

std::vector<Detection> HeatmapBoxes(const cv::Mat& heatmap, cv::Size image_size, const HeatmapOptions& options);

}  // namespace avdet::baselines
