// make_large_case DIR [IMAGES GT_BOXES PREDICTIONS]: writes DIR/gt.json and
// DIR/pred.json (default 50000 images, 100000 boxes, 200000 predictions).
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "large_case.h"

int main(int argc, char** argv) {
  if ((argc != 2 && argc != 5) || argv[1][0] == '-') {
    std::fprintf(stderr, "usage: %s DIR [IMAGES GT_BOXES PREDICTIONS]\n", argv[0]);
    return 2;
  }
  avdet::bench::LargeCaseOptions options;
  if (argc == 5) {
    options.images = std::atoi(argv[2]);
    options.gt_boxes = std::atoi(argv[3]);
    options.predictions = std::atoi(argv[4]);
  }
  try {
    avdet::bench::WriteLargeCase(argv[1], options);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
