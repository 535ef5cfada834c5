// Pascal VOC XML as labelImg writes it (io/voc_reader.h).
#include "avdet/io/voc_reader.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = avdet::fuzz::WriteInput(data, size, "img_1_1000.xml");
  return avdet::fuzz::Accept([&] { avdet::ReadVocFile(path, "scene/img_1_1000"); });
}
