#include "avdet/metrics/protocol.h"

#include "avdet/core/enum_names.h"

namespace avdet {

namespace {

constexpr EnumName<Protocol> kProtocolNames[] = {
    {Protocol::kCoco, "coco"}, {Protocol::kVoc, "voc"}, {Protocol::kVoc11, "voc11"}};

}  // namespace

std::string_view ProtocolName(Protocol protocol) { return NameOf(kProtocolNames, protocol); }

std::optional<Protocol> ProtocolFromName(std::string_view name) { return ValueOf(kProtocolNames, name); }

}  // namespace avdet
