// The evaluation protocols avdet implements, and their names.
//
//   coco   pycocotools COCOeval (bbox, one category, area "all", maxDets):
//          IoU without +1, per-image stable score sort and maxDets
//          truncation, greedy matching where among equal IoUs the last
//          ground truth wins, crowd regions, 101-point interpolated AP.
//   voc    Pascal VOC devkit (2010+): IoU with the +1 pixel convention,
//          global stable score sort, greedy matching where among equal IoUs
//          the first ground truth wins, a detection whose best ground truth
//          is taken is a false positive, "difficult" boxes are ignored,
//          all-point interpolated AP.
//   voc11  as voc, with the 11-point interpolated AP of VOC 2007.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace avdet {

enum class Protocol { kCoco, kVoc, kVoc11 };

std::string_view ProtocolName(Protocol protocol);
std::optional<Protocol> ProtocolFromName(std::string_view name);

// True for the protocols that use the +1 pixel IoU and VOC matching.
inline bool IsVocFamily(Protocol protocol) { return protocol != Protocol::kCoco; }

}  // namespace avdet
