// Image sizes from headers (io/image_size.h): JPEG (with EXIF orientation)
// and PNG, chosen by the input's first byte.
#include "avdet/io/image_size.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const bool png = size > 0 && (data[0] & 1);
  const std::string path = avdet::fuzz::WriteInput(data, size, png ? "image.png" : "image.jpg");
  return avdet::fuzz::Accept([&] { avdet::ReadImageSize(path); });
}
