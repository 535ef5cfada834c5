// Intersection over union, one matrix per image.
//
// Rows are predictions, columns ground truths. Two conventions:
//   kContinuous (COCO): inter = max(0, min(x2) - max(x1)) * max(0, min(y2) - max(y1))
//       with x2 = x + w, computed exactly as pycocotools' maskApi bbIou does;
//       IoU = inter / (area_p + area_g - inter). For a crowd ground truth
//       IoU = inter / area_p. Zero-area boxes have IoU 0 with everything.
//   kPlusOne (VOC devkit): corners are treated as inclusive pixel indices,
//       widths are x2 - x1 + 1, so a zero-width box is one pixel wide; a
//       pair whose +1 intersection width or height is <= 0 has IoU 0.
// The result is always in [0, 1] for valid (non-negative size) boxes.
#pragma once

#include <span>

#include "avdet/core/box.h"
#include "avdet/core/matrix.h"

namespace avdet {

enum class IouConvention { kContinuous, kPlusOne };

// IoU of one prediction with one ground truth.
double Iou(const Box& pred, const Box& gt, IouConvention convention, bool gt_crowd = false);

// out(i, j) = IoU(preds[i], gts[j]); `out` is resized to preds x gts.
void IouMatrix(std::span<const Detection> preds, std::span<const Detection> gts,
               IouConvention convention, Matrix* out);

}  // namespace avdet
