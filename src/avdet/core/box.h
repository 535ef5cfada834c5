// Box and Detection: the value types every other layer speaks.
//
// A Box is an axis-aligned rectangle in continuous pixel coordinates,
// stored as COCO stores it: top-left corner (x, y), width w and height h.
// Boxes with w == 0 or h == 0 are legal (degenerate, zero area); negative
// sizes are rejected at the IO boundary and never reach the metrics.
//
// A Detection is a Box with a confidence score and a class label. Ground
// truth uses the same type with score 1; its two flags say how evaluators
// treat it:
//   ignore: the box neither counts as a positive nor penalises a match
//           (VOC "difficult", COCO "iscrowd" or out-of-range area);
//   crowd:  COCO crowd semantics: IoU is intersection over the detection's
//           area and one crowd box may absorb several detections.
#pragma once

#include <cstdint>
#include <ostream>

namespace avdet {

// A Detection's label when it has no class (a source without classes).
inline constexpr int32_t kNoLabel = -1;

struct Box {
  double x = 0.0;  // left edge
  double y = 0.0;  // top edge
  double w = 0.0;  // width, >= 0
  double h = 0.0;  // height, >= 0

  double Area() const { return w * h; }
  double CenterX() const { return x + w / 2.0; }
  double CenterY() const { return y + h / 2.0; }
  double Right() const { return x + w; }
  double Bottom() const { return y + h; }

  static Box FromCorners(double x_min, double y_min, double x_max, double y_max) {
    return Box{x_min, y_min, x_max - x_min, y_max - y_min};
  }

  friend bool operator==(const Box&, const Box&) = default;
};

struct Detection {
  Box box;
  double score = 1.0;   // ground truth: 1
  bool ignore = false;  // ground truth only: excluded from positives
  bool crowd = false;   // ground truth only: COCO crowd region
  // The class: an index into the owning set's class_names, kNoLabel if none.
  int32_t label = kNoLabel;
  // Ground truth only: the COCO "area" member, which pycocotools compares
  // with its area ranges; < 0 when the source has none (box.Area() is used).
  double area = -1.0;

  // The area COCO's area ranges see.
  double RangeArea() const { return area >= 0.0 ? area : box.Area(); }

  friend bool operator==(const Detection&, const Detection&) = default;
};

std::ostream& operator<<(std::ostream& os, const Box& box);
std::ostream& operator<<(std::ostream& os, const Detection& detection);

}  // namespace avdet
