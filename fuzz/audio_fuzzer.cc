// Audio headers and samples through libsndfile (io/audio_file.h): open,
// then read (at most 64k frames) and seek.
#include <algorithm>
#include <vector>

#include "avdet/io/audio_file.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = avdet::fuzz::WriteInput(data, size, "audio.wav");
  return avdet::fuzz::Accept([&] {
    avdet::AudioReader reader(path);
    std::vector<float> block(static_cast<size_t>(reader.channels()) * 1024);
    int64_t total = 0;
    while (total < 65536) {
      const int64_t n = reader.Read(block.data(), 1024);
      if (n <= 0) break;
      total += n;
    }
    if (reader.frames() > 0) reader.Seek(reader.frames() / 2);
  });
}
