// NumPy .npy heatmaps (baselines/heatmap.h), then turned into boxes.
#include "avdet/baselines/heatmap.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = avdet::fuzz::WriteInput(data, size, "heatmap.npy");
  return avdet::fuzz::Accept([&] {
    const cv::Mat heatmap = avdet::baselines::ReadNpyHeatmap(path);
    avdet::baselines::HeatmapOptions options;
    options.dir = ".";
    avdet::baselines::HeatmapBoxes(heatmap, cv::Size(64, 48), options);
  });
}
