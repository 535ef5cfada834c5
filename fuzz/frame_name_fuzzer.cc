// Image names img_<number>_<timestamp> (io/image_sequence.h).
#include <string_view>

#include "avdet/io/image_sequence.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view stem(reinterpret_cast<const char*>(data), size);
  const auto name = avdet::ParseFrameName(stem);
  if (name && name->timestamp) avdet::DetectTimestampUnit(*name->timestamp);
  return 0;
}
