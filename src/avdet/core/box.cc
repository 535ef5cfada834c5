#include "avdet/core/box.h"

namespace avdet {

std::ostream& operator<<(std::ostream& os, const Box& box) {
  return os << "Box(x=" << box.x << ", y=" << box.y << ", w=" << box.w
            << ", h=" << box.h << ")";
}

std::ostream& operator<<(std::ostream& os, const Detection& detection) {
  os << "Detection(" << detection.box << ", score=" << detection.score;
  if (detection.ignore) os << ", ignore";
  if (detection.crowd) os << ", crowd";
  return os << ")";
}

}  // namespace avdet
