#include "avdet/audio/noise.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <filesystem>

#include "avdet/core/random.h"
#include "avdet/audio/volume.h"
#include "avdet/core/error.h"
#include "avdet/io/audio_file.h"
#include "avdet/io/output_files.h"

namespace avdet {

bool NoiseOptions::IsValid(std::string* error) const {
  if (!(snr_db >= kMinSnrDb && snr_db <= kMaxSnrDb)) return Invalid(error, "the SNR must be a number of dB from -200 to 400");
  if (!(window_s == 0 || (window_s > 0 && window_s <= kMaxPowerWindowS))) {
    return Invalid(error, "the power window must be 0 (the whole recording) or from 0 to 3600 s");
  }
  return true;
}

NoiseReport AddNoiseToFile(const std::string& in, const std::string& out, const NoiseOptions& options) {
  RefuseOutputOverInput(out, {in});
  if (std::string error; !options.IsValid(&error)) throw std::invalid_argument(error);
  AudioReader reader(in);
  NoiseReport report;
  report.frames = reader.frames();
  report.signal_power = ChannelPower(reader);
  const int channels = reader.channels();
  for (double p : report.signal_power) report.noise_sigma.push_back(NoiseSigma(p, options.snr_db));

  AudioFormat format;
  format.sample_rate = reader.sample_rate();
  format.channels = channels;
  format.sndfile_format = reader.sndfile_format();
  AudioWriter writer(out, format, reader.frames());
  Gaussian gauss(options.seed);
  // A window longer than the recording is the recording: the buffer never
  // exceeds the file.
  const int64_t window =
      options.window_s > 0
          ? std::clamp<int64_t>(std::llround(options.window_s * reader.sample_rate()), 1,
                                std::max<int64_t>(1, reader.frames()))
          : int64_t{1} << 16;
  std::vector<float> block(static_cast<size_t>(window) * static_cast<size_t>(channels));
  std::vector<double> sigma = report.noise_sigma;
  reader.Seek(0);
  for (;;) {
    const int64_t n = reader.Read(block.data(), window);
    if (n <= 0) break;
    if (options.window_s > 0) {  // this window's own power
      for (int c = 0; c < channels; ++c) {
        double p = 0;
        for (int64_t i = 0; i < n; ++i) {
          const double v = block[static_cast<size_t>(i * channels + c)];
          p += v * v;
        }
        sigma[static_cast<size_t>(c)] = NoiseSigma(p / static_cast<double>(n), options.snr_db);
      }
    }
    for (int64_t i = 0; i < n; ++i) {
      for (int c = 0; c < channels; ++c) {
        block[static_cast<size_t>(i * channels + c)] +=
            static_cast<float>(sigma[static_cast<size_t>(c)] * gauss.Next());
      }
    }
    writer.Write(block.data(), n);
  }
  writer.Close();
  report.clipped_samples = writer.clipped_samples();
  return report;
}

std::vector<double> MeasureSnr(const std::string& clean, const std::string& noisy) {
  AudioReader a(clean), b(noisy);
  if (a.channels() != b.channels() || a.frames() != b.frames()) {
    throw InputError(noisy, "", "has another shape than " + clean);
  }
  const int channels = a.channels();
  std::vector<double> signal(static_cast<size_t>(channels), 0.0), diff(static_cast<size_t>(channels), 0.0);
  std::vector<float> x(static_cast<size_t>(65536 * channels)), y(x.size());
  for (;;) {
    const int64_t n = a.Read(x.data(), 65536);
    if (n <= 0 || b.Read(y.data(), n) != n) break;
    for (int64_t i = 0; i < n * channels; ++i) {
      const double s = x[static_cast<size_t>(i)], d = y[static_cast<size_t>(i)] - s;
      signal[static_cast<size_t>(i % channels)] += s * s;
      diff[static_cast<size_t>(i % channels)] += d * d;
    }
  }
  std::vector<double> snr;
  for (int c = 0; c < channels; ++c) {
    snr.push_back(10.0 * std::log10(signal[static_cast<size_t>(c)] / diff[static_cast<size_t>(c)]));
  }
  return snr;
}

}  // namespace avdet
