// Baseline presets (io/baseline_preset.h), applied to every baseline as
// `avdet baseline --preset` applies them.
#include "avdet/baselines/baseline.h"
#include "avdet/io/baseline_preset.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = avdet::fuzz::WriteInput(data, size, "preset.json");
  return avdet::fuzz::Accept([&] {
    const avdet::BaselinePreset preset = avdet::ReadBaselinePreset(path);
    for (const std::string_view name : avdet::baselines::BaselineNames()) {
      avdet::baselines::BaselineOptions options;
      options.kind = *avdet::baselines::BaselineFromName(name);
      std::string error;
      options.ApplyPreset(preset, &error);
    }
  });
}
