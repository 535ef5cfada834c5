// The pre-trained-detector baseline (Sec. V-A): boxes of the COCO vehicle
// classes (car, motorcycle, bus, truck) from
//   - an ONNX model run with OpenCV's dnn module: the image letterboxed to
//     input_size x input_size (grey padding 114, RGB, scaled to [0, 1]); the
//     output decoded as one of the common YOLO exports:
//       (1, N, 85)  YOLOv5/v7: cx, cy, w, h, objectness, 80 class scores
//       (1, 84, N)  YOLOv8/v11: cx, cy, w, h, 80 class scores (transposed)
//       (1, N, 84)  the same, untransposed
//     score = objectness x class score (v5) or the class score (v8), kept
//     at >= confidence, then non-maximum suppression per class at nms_iou;
//     any other output shape is an error naming the model;
//   - or detections another program exported, as COCO results JSON keyed by
//     the frame keys (string image_id); category_id, when present, must be a
//     COCO vehicle category (3, 4, 6, 8) unless all_categories is set.
#pragma once

#include <opencv2/core.hpp>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "avdet/core/box.h"

namespace avdet::baselines {

struct DetectorOptions {
  std::string model;        // .onnx file
  std::string detections;   // or COCO results JSON
  int input_size = 640;
  double confidence = 0.25;
  double nms_iou = 0.45;
  bool all_categories = false;
  bool Set(const std::string& name, double value);
  bool IsValid(std::string* error) const;
};

// The 0-based class indices of an 80-class COCO model that are vehicles:
// car 2, motorcycle 3, bus 5, truck 7.
bool IsVehicleClass(int index);

class Detector {
 public:
  explicit Detector(const DetectorOptions& options);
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
