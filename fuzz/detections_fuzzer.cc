// Exported detections of the detector baselines (baselines/detector.h):
// COCO results read against one frame's key, then looked up for it.
#include <opencv2/core.hpp>

#include "avdet/baselines/detector.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = avdet::fuzz::WriteInput(data, size, "detections.json");
  return avdet::fuzz::Accept([&] {
    avdet::baselines::DetectorOptions options;
    options.detections = path;
    if (size > 0 && (data[0] & 1)) options.classes.clear();  // every class
    avdet::baselines::Detector detector(options,
                                        avdet::baselines::ReadExportedDetections(options, {"scene/img_1_100", "00001"}));
    detector.Detect(cv::Mat(), "scene/img_1_100");
  });
}
