// published-results.json (report/paper_tables.h).
#include "avdet/report/paper_tables.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = avdet::fuzz::WriteInput(data, size, "published-results.json");
  return avdet::fuzz::Accept([&] { avdet::ReadPublishedResults(path); });
}
