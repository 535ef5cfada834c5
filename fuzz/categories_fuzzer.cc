// A categories file for --pred-categories (io/categories.h).
#include "avdet/io/categories.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = avdet::fuzz::WriteInput(data, size, "categories.json");
  return avdet::fuzz::Accept([&] { avdet::ReadCategoriesFile(path); });
}
