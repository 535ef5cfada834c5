// The pre-trained-detector baseline (Sec. V-A): boxes of the selected
// classes (by default COCO's vehicles: car, motorcycle, bus, truck) from
//   - an ONNX model run with OpenCV's dnn module: the image letterboxed to
//     input_size x input_size (grey padding 114, RGB, scaled to [0, 1]); the
//     output decoded as one of the common YOLO exports:
//       (1, N, 85)  YOLOv5/v7: cx, cy, w, h, objectness, 80 class scores
//       (1, 84, N)  YOLOv8/v11: cx, cy, w, h, 80 class scores (transposed)
//       (1, N, 84)  the same, untransposed
//     score = objectness x class score (v5) or the class score (v8), kept
//     at >= confidence, then non-maximum suppression per class at nms_iou;
//     any other output shape is an error naming the model;
//   - or detections another program exported, as COCO results JSON, read
//     by the scorer's own reader (io/coco_reader.h): image_id matched to the
//     frame keys by the image-key rules (io/image_keys.h: exact key, stem,
//     an integer equal to a numeric stem), category_id named through
//     `pred_categories` (io/categories.h, default COCO's 1..90 ids), kept
//     when its name is selected (or it has no category_id) and its score
//     >= confidence. Exported detections for frames outside the run are
//     dropped.
// The model's 80 class indices are COCO's contiguous 0..79 names.
#pragma once

#include <opencv2/core.hpp>

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "avdet/core/box.h"
#include "avdet/core/parameters.h"

namespace avdet::baselines {

// The largest model input side, in pixels.
inline constexpr int kMaxDetectorInput = 4096;

struct DetectorOptions {
  std::string model;        // .onnx file
  std::string detections;   // or COCO results JSON
  int input_size = 640;     // the model's square input, pixels
  double confidence = 0.25; // boxes need a score >= this (both sources)
  double nms_iou = 0.45;    // model: non-maximum suppression IoU per class
  // The class names kept; empty: every class.
  std::vector<std::string> classes = {"car", "motorcycle", "bus", "truck"};
  // Names of the exported detections' category ids: "coco" (1..90),
  // "coco80" (0..79) or a categories file (io/categories.h).
  std::string pred_categories = "coco";

  // The numeric fields set by --set and `avdet tune` (core/parameters.h);
  // input_size has its own option.
  static std::span<const Parameter<DetectorOptions>> ParameterTable();
  // One source, input_size in [8, kMaxDetectorInput], the table's ranges.
  bool IsValid(std::string* error) const;
};

// True if COCO class index `index` (0..79) is one of `classes` (all when empty).
bool IsSelectedClass(int index, const std::vector<std::string>& classes);

// Exported detections by frame key, read once for a whole run.
using ExportedDetections = std::map<std::string, std::vector<Detection>>;
// Reads options.detections for the frames `keys`; warns through `warn`
// (when set) about detections of other frames, which are dropped.
std::shared_ptr<const ExportedDetections> ReadExportedDetections(
    const DetectorOptions& options, const std::vector<std::string>& keys,
    const std::function<void(const std::string&)>& warn = {});

class Detector {
 public:
  // `exported` holds the detections when options.detections is set.
  Detector(const DetectorOptions& options, std::shared_ptr<const ExportedDetections> exported = nullptr);
  ~Detector();
  // Boxes in the image's pixel coordinates. `key` looks detections up in the
  // JSON source; the ONNX source runs the model on `image`.
  std::vector<Detection> Detect(const cv::Mat& image, const std::string& key);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Decodes a YOLO output (exposed for tests): `output` as the network
// returned it, `scale` and (pad_x, pad_y) the letterbox that was applied.
std::vector<Detection> DecodeYolo(const cv::Mat& output, double scale, double pad_x, double pad_y,
                                  const DetectorOptions& options, const std::string& model_name);

}  // namespace avdet::baselines
