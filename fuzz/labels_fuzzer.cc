// labels.txt, runs of images with a moving vehicle (io/labels_reader.h).
#include "avdet/io/labels_reader.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = avdet::fuzz::WriteInput(data, size, "labels.txt");
  return avdet::fuzz::Accept([&] {
    avdet::ReadLabels(path, 1000, 0);
    avdet::ReadLabels(path, 1000, 1);
  });
}
