// Binary masks to boxes: one box per 8-connected component of at least
// `min_area` pixels, scored by the mean of `strength` over the component,
// its sum, or its maximum (the heatmap baseline), scaled back by `scale` when the mask was
// computed on a resized image.
#pragma once

#include <opencv2/core.hpp>

#include <vector>

#include "avdet/core/box.h"

namespace avdet::baselines {

// The largest morphology kernel a parameter may ask for, in pixels.
inline constexpr int kMaxKernelPixels = 4096;

enum class ComponentScore { kMean, kSum, kMax };

std::vector<Detection> ComponentsToBoxes(const cv::Mat& mask, const cv::Mat& strength, int min_area,
                                         ComponentScore score = ComponentScore::kMean, double scale = 1.0);

// `size` scaled by `s`, at least one pixel each way (a frame of a few pixels
// at a small working scale still has one).
cv::Size ScaledSize(cv::Size size, double s);

}  // namespace avdet::baselines
