// Euclidean distance between box centres, one matrix per image.
//
// Rows are predictions, columns ground truths; the centre of a box is
// (x + w/2, y + h/2) in the continuous COCO convention, for every protocol.
#pragma once

#include <span>

#include "avdet/core/box.h"
#include "avdet/core/matrix.h"

namespace avdet {

double CenterDistance(const Box& a, const Box& b);

void CenterDistanceMatrix(std::span<const Detection> preds, std::span<const Detection> gts,
                          Matrix* out);

}  // namespace avdet
