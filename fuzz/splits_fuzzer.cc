// Splits files (io/splits_reader.h), each split then matched against keys.
#include "avdet/core/split.h"
#include "avdet/io/splits_reader.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = avdet::fuzz::WriteInput(data, size, "splits.json");
  return avdet::fuzz::Accept([&] {
    avdet::ImageInfo image;
    image.key = "drive_handheld_2/img_4_400";
    image.scene = "drive_handheld_2";
    for (const avdet::Split& split : avdet::ReadSplits(path)) split.Contains(image);
  });
}
