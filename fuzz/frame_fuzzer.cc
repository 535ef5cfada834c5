// Image frames through the baselines' frame source (baselines/frame_source.h):
// the header check, the truncated-JPEG check and OpenCV's decoder, on a
// JPEG, PNG or BMP name chosen by the input's first byte.
#include "avdet/baselines/frame_source.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const char* kNames[] = {"frame.jpg", "frame.png", "frame.bmp"};
  const std::string path = avdet::fuzz::WriteInput(data, size, kNames[size > 0 ? data[0] % 3 : 0]);
  return avdet::fuzz::Accept([&] { avdet::baselines::ReadFrame(path); });
}
