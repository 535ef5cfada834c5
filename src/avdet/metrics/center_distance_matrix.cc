#include "avdet/metrics/center_distance_matrix.h"

#include <cmath>

namespace avdet {

double CenterDistance(const Box& a, const Box& b) {
  const double dx = a.CenterX() - b.CenterX();
  const double dy = a.CenterY() - b.CenterY();
  return std::sqrt(dx * dx + dy * dy);
}

void CenterDistanceMatrix(std::span<const Detection> preds, std::span<const Detection> gts,
                          Matrix* out) {
  out->Resize(preds.size(), gts.size());
  for (size_t i = 0; i < preds.size(); ++i) {
    for (size_t j = 0; j < gts.size(); ++j) {
      (*out)(i, j) = CenterDistance(preds[i].box, gts[j].box);
    }
  }
}

}  // namespace avdet
