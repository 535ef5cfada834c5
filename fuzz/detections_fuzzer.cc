// Exported detections of the detector baselines (baselines/detector.h):
// COCO results keyed by frame, then looked up for one frame.
#include <opencv2/core.hpp>

#include "avdet/baselines/detector.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = avdet::fuzz::WriteInput(data, size, "detections.json");
  return avdet::fuzz::Accept([&] {
    avdet::baselines::DetectorOptions options;
    options.detections = path;
    options.all_categories = size > 0 && (data[0] & 1);
    avdet::baselines::Detector detector(options);
    detector.Detect(cv::Mat(), "scene/img_1_100");
  });
}
