// Middlebury .flo optical flow (baselines/flow.h), then turned into boxes.
#include "avdet/baselines/flow.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = avdet::fuzz::WriteInput(data, size, "flow.flo");
  return avdet::fuzz::Accept([&] {
    const cv::Mat flow = avdet::baselines::ReadFloMat(path);
    avdet::baselines::FlowOptions options;
    options.min_area = 1;
    avdet::baselines::FlowBoxes(avdet::baselines::FlowMagnitude(flow, options), options);
  });
}
