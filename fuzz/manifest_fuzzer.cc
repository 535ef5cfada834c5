// Experiment manifests of `avdet tables` (report/paper_tables.h).
#include "avdet/report/paper_tables.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = avdet::fuzz::WriteInput(data, size, "manifest.json");
  return avdet::fuzz::Accept([&] { avdet::ReadManifest(path); });
}
