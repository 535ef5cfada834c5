// A random evaluation case shared by the metrics tests.
#pragma once

#include <random>
#include <string>
#include <vector>

#include "avdet/core/dataset.h"

namespace avdet::testing {

// Random images: 0-3 ground-truth boxes and 0-5 predictions each, with
// distinct scores, so that no two predictions tie.
struct RandomCase {
  std::vector<ImageInfo> images;
  std::vector<std::vector<Detection>> gt, pred;
};

inline RandomCase MakeRandomCase(size_t n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  RandomCase c;
  for (size_t i = 0; i < n; ++i) {
    ImageInfo info;
    info.key = (i % 3 ? "static/img_" : "handheld/img_") + std::to_string(i);
    info.scene = SceneOfKey(info.key);
    info.width = 640;
    info.height = 480;
    c.images.push_back(info);
    std::vector<Detection> g, p;
    const int ng = static_cast<int>(rng() % 4), np = static_cast<int>(rng() % 6);
    for (int k = 0; k < ng; ++k) {
      g.push_back(Detection{Box{u(rng) * 500, u(rng) * 400, 20 + u(rng) * 100, 20 + u(rng) * 60}});
    }
    for (int k = 0; k < np; ++k) {
      Box b = !g.empty() && u(rng) < 0.6 ? g[rng() % g.size()].box : Box{u(rng) * 500, u(rng) * 400, 40, 30};
      b.x += (u(rng) - 0.5) * 20;
      b.y += (u(rng) - 0.5) * 20;
      p.push_back(Detection{b, u(rng)});
    }
    c.gt.push_back(g);
    c.pred.push_back(p);
  }
  return c;
}

inline PredictionSet Predictions(const std::vector<std::vector<Detection>>& per_image) {
  std::vector<Detection> boxes;
  std::vector<uint32_t> image_of;
  for (size_t i = 0; i < per_image.size(); ++i) {
    for (const Detection& d : per_image[i]) {
      boxes.push_back(d);
      image_of.push_back(static_cast<uint32_t>(i));
    }
  }
  PredictionSet p;
  p.Assign(per_image.size(), boxes, image_of);
  return p;
}

}  // namespace avdet::testing
