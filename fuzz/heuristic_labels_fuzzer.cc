// labels.txt through the volume heuristic's precision (audio/heuristic.h,
// io/labels_reader.h): a fixed 4-channel, 4 s recording at 2 kHz with 32
// images at 10 Hz (written once), and the input as its labels.txt, run as
// `avdet heuristic --audio --frames --labels` runs it, with the first index
// 0 and 1, then the precisions combined as the command combines them.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "avdet/audio/heuristic.h"
#include "avdet/io/audio_file.h"
#include "fuzz_input.h"

namespace {

namespace fs = std::filesystem;

avdet::RecordingInput g_input;

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const std::string dir = avdet::fuzz::PrivateDirectory();
  // The recording: a tone whose loudness rises and falls, a little
  // different on each channel.
  const int rate = 2000, channels = 4, frames = 4 * rate;
  std::vector<float> samples(static_cast<size_t>(frames) * channels);
  for (int i = 0; i < frames; ++i) {
    const double t = static_cast<double>(i) / rate;
    const double envelope = 0.05 + 0.9 * std::exp(-std::pow((t - 1.7) / 0.5, 2));
    for (int c = 0; c < channels; ++c) {
      samples[static_cast<size_t>(i) * channels + c] =
          static_cast<float>(envelope * (1.0 - 0.15 * c) * std::sin(2 * M_PI * (220 + 40 * c) * t));
    }
  }
  avdet::AudioFormat format;
  format.sample_rate = rate;
  format.channels = channels;
  const std::string audio = dir + "/recording.wav";
  avdet::AudioWriter writer(audio, format, frames);
  writer.Write(samples.data(), frames);
  writer.Close();
  // Its images (never decoded: only their names are read), 100 ms apart.
  const std::string images = dir + "/cam0_rectified";
  fs::create_directories(images);
  for (int n = 0; n < 32; ++n) {
    char name[64];
    std::snprintf(name, sizeof(name), "/img_%05d_%lld.jpg", n, 1632878897000LL + 100LL * n);
    std::ofstream(images + name) << "";
  }
  g_input = avdet::RecordingInput{"recording", audio, images, "", 0};
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  avdet::RecordingInput input = g_input;
  input.labels_path = avdet::fuzz::WriteInput(data, size, "labels.txt");
  const avdet::FrameTimeOptions times;
  avdet::VolumeOptions volume;
  volume.window_s = 0.1;
  volume.block_frames = 1500;  // several blocks, each cut at window bounds
  const avdet::HeuristicOptions options;
  std::vector<avdet::HeuristicPrecision> parts;
  for (int base : {0, 1}) {
    input.labels_base = base;
    avdet::fuzz::Accept([&] {
      const avdet::RecordingHeuristic r = avdet::RunHeuristic(input, times, volume, options);
      if (r.precision) parts.push_back(*r.precision);
    });
  }
  if (!parts.empty()) avdet::Combine(parts);
  return 0;
}
