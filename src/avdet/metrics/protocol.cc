#include "avdet/metrics/protocol.h"

namespace avdet {

std::string_view ProtocolName(Protocol protocol) {
  switch (protocol) {
    case Protocol::kCoco: return "coco";
    case Protocol::kVoc: return "voc";
    case Protocol::kVoc11: return "voc11";
  }
  return "unknown";
}

std::optional<Protocol> ProtocolFromName(std::string_view name) {
  for (Protocol p : {Protocol::kCoco, Protocol::kVoc, Protocol::kVoc11}) {
    if (ProtocolName(p) == name) return p;
  }
  return std::nullopt;
}

}  // namespace avdet
