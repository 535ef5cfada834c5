#include "avdet/metrics/iou.h"

#include <algorithm>

namespace avdet {

double Iou(const Box& pred, const Box& gt, IouConvention convention, bool gt_crowd) {
  if (convention == IouConvention::kContinuous) {
    // Operation order follows pycocotools maskApi.c bbIou, so that results
    // agree bit for bit (IoU exactly at a threshold is common in tests).
    const double w = std::min(pred.w + pred.x, gt.w + gt.x) - std::max(pred.x, gt.x);
    if (w <= 0) return 0.0;
    const double h = std::min(pred.h + pred.y, gt.h + gt.y) - std::max(pred.y, gt.y);
    if (h <= 0) return 0.0;
    const double inter = w * h;
    const double pred_area = pred.w * pred.h;
    const double union_area = gt_crowd ? pred_area : pred_area + gt.w * gt.h - inter;
    return inter / union_area;
  }
  // VOC devkit (voc_eval): inclusive pixel corners.
  const double px2 = pred.x + pred.w, py2 = pred.y + pred.h;
  const double gx2 = gt.x + gt.w, gy2 = gt.y + gt.h;
  const double iw = std::min(px2, gx2) - std::max(pred.x, gt.x) + 1.0;
  const double ih = std::min(py2, gy2) - std::max(pred.y, gt.y) + 1.0;
  if (iw <= 0 || ih <= 0) return 0.0;
  const double inter = iw * ih;
  const double union_area = (px2 - pred.x + 1.0) * (py2 - pred.y + 1.0) +
                            (gx2 - gt.x + 1.0) * (gy2 - gt.y + 1.0) - inter;
  return inter / union_area;
}

void IouMatrix(std::span<const Detection> preds, std::span<const Detection> gts,
               IouConvention convention, Matrix* out) {
  out->Resize(preds.size(), gts.size());
  for (size_t i = 0; i < preds.size(); ++i) {
    for (size_t j = 0; j < gts.size(); ++j) {
      (*out)(i, j) = Iou(preds[i].box, gts[j].box, convention, gts[j].crowd);
    }
  }
}

}  // namespace avdet
