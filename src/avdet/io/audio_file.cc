#include "avdet/io/audio_file.h"

#include <sndfile.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "avdet/core/error.h"
#include "avdet/core/output_error.h"
#include "avdet/io/input_file.h"
#include "avdet/io/output_files.h"

namespace avdet {

struct AudioWriter::Impl {
  std::string path;
  OutputFileTarget target;
  std::string temp;
  AudioFormat format;
  SNDFILE* file = nullptr;
};

AudioWriter::AudioWriter(std::string path, const AudioFormat& format, int64_t expected_frames)
    : impl_(std::make_unique<Impl>()) {
  impl_->path = std::move(path);
  impl_->format = format;
  impl_->target = ResolveOutputFile(impl_->path);  // links followed, devices written through
  impl_->temp = impl_->target.TemporaryName();
  const int bytes = format.encoding == SampleEncoding::kPcm16 ? 2 : 4;
  const bool large = expected_frames * format.channels * bytes > (int64_t{4} << 30) - (1 << 20);
  SF_INFO info{};
  info.samplerate = format.sample_rate;
  info.channels = format.channels;
  info.format = (large ? SF_FORMAT_RF64 : SF_FORMAT_WAV) |
                (format.encoding == SampleEncoding::kPcm16 ? SF_FORMAT_PCM_16 : SF_FORMAT_FLOAT);
  if (format.sndfile_format != 0) {
    info.format = format.sndfile_format;
    const int container = info.format & SF_FORMAT_TYPEMASK;
    if (container == SF_FORMAT_WAV && large) info.format = (info.format & ~SF_FORMAT_TYPEMASK) | SF_FORMAT_RF64;
  }
  RegisterTemporary(impl_->temp);  // removed if the run is interrupted
  impl_->file = sf_open(impl_->temp.c_str(), SFM_WRITE, &info);
  if (!impl_->file) {
    UnregisterTemporary(impl_->temp);
    throw OutputError(impl_->path, std::string("cannot write audio: ") + sf_strerror(nullptr));
  }
  // Float input in [-1, 1] maps to the full 16-bit range, clipped beyond.
  sf_command(impl_->file, SFC_SET_CLIPPING, nullptr, SF_TRUE);
  // No PEAK chunk: libsndfile stamps it with the time of writing, so that
  // the same samples written a second apart gave other bytes (a float WAV's
  // seeded noise compared unequal once a run crossed a second).
  sf_command(impl_->file, SFC_SET_ADD_PEAK_CHUNK, nullptr, SF_FALSE);
}

AudioWriter::~AudioWriter() {
  if (impl_ && impl_->file) {
    sf_close(impl_->file);
    std::remove(impl_->temp.c_str());
    UnregisterTemporary(impl_->temp);
  }
}

void AudioWriter::Write(const float* interleaved, int64_t frames) {
  const int subtype = impl_->format.sndfile_format & SF_FORMAT_SUBMASK;
  const bool integer = impl_->format.sndfile_format == 0
                           ? impl_->format.encoding == SampleEncoding::kPcm16
                           : !(subtype == SF_FORMAT_FLOAT || subtype == SF_FORMAT_DOUBLE);
  if (integer) {
    const int64_t n = frames * impl_->format.channels;
    for (int64_t i = 0; i < n; ++i) clipped_ += std::fabs(interleaved[i]) > 1.0f ? 1 : 0;
  }
  if (sf_writef_float(impl_->file, interleaved, frames) != frames) {
    throw OutputError(impl_->path, std::string("audio write failed: ") + sf_strerror(impl_->file));
  }
}

void AudioWriter::Close() {
  if (!impl_->file) return;
  const int status = sf_close(impl_->file);
  impl_->file = nullptr;
  if (status != 0) {
    std::remove(impl_->temp.c_str());
    UnregisterTemporary(impl_->temp);
    throw OutputError(impl_->path, "closing the audio file failed");
  }
  try {
    CommitTemporaryFile(impl_->temp, impl_->target, impl_->path);
  } catch (...) {
    UnregisterTemporary(impl_->temp);
    throw;
  }
  UnregisterTemporary(impl_->temp);
}

struct AudioReader::Impl {
  std::string path;
  SF_INFO info{};
  SNDFILE* file = nullptr;
  int64_t position = 0;  // the next frame Read returns
};

AudioReader::AudioReader(std::string path) : impl_(std::make_unique<Impl>()) {
  impl_->path = std::move(path);
  OpenInputFile(impl_->path, "an audio file", /*binary=*/true);  // names a missing file or a directory
  impl_->file = sf_open(impl_->path.c_str(), SFM_READ, &impl_->info);
  if (!impl_->file) {
    throw InputError(impl_->path, "", std::string("cannot open as audio: ") + sf_strerror(nullptr));
  }
  if (impl_->info.channels <= 0) {
    sf_close(impl_->file);
    impl_->file = nullptr;
    throw InputError(impl_->path, "", "the audio file has no channel");
  }
  // A header's rate and channel count size every buffer: bounded here.
  if (impl_->info.samplerate < 1 || impl_->info.samplerate > kMaxSampleRate) {
    const int rate = impl_->info.samplerate;
    sf_close(impl_->file);
    impl_->file = nullptr;
    throw InputError(impl_->path, "header", "a sample rate of " + std::to_string(rate) + " Hz; expected 1 to " +
                                                std::to_string(kMaxSampleRate) + " Hz");
  }
  if (impl_->info.channels > kMaxChannels) {
    const int channels = impl_->info.channels;
    sf_close(impl_->file);
    impl_->file = nullptr;
    throw InputError(impl_->path, "header", std::to_string(channels) + " channels; expected at most " +
                                                std::to_string(kMaxChannels));
  }
}

AudioReader::~AudioReader() {
  if (impl_ && impl_->file) sf_close(impl_->file);
}

int AudioReader::sample_rate() const { return impl_->info.samplerate; }
int AudioReader::channels() const { return impl_->info.channels; }
int64_t AudioReader::frames() const { return impl_->info.frames; }
int AudioReader::sndfile_format() const { return impl_->info.format; }
bool AudioReader::is_integer_format() const {
  const int subtype = impl_->info.format & SF_FORMAT_SUBMASK;
  return !(subtype == SF_FORMAT_FLOAT || subtype == SF_FORMAT_DOUBLE);
}
const std::string& AudioReader::path() const { return impl_->path; }

int64_t AudioReader::Read(float* interleaved, int64_t frames) {
  const int64_t n = sf_readf_float(impl_->file, interleaved, frames);
  // A NaN or infinite sample would turn every volume and noise figure of
  // its channel into NaN: refused, with its place.
  const int64_t samples = n * impl_->info.channels;
  // A NaN or infinity has every exponent bit set: an integer OR over the
  // block (which the compiler vectorises) finds one, then its place is looked up.
  uint32_t special = 0;
  for (int64_t i = 0; i < samples; ++i) {
    uint32_t bits;
    std::memcpy(&bits, interleaved + i, sizeof bits);
    special |= static_cast<uint32_t>((bits & 0x7f800000u) == 0x7f800000u);
  }
  for (int64_t i = 0; special != 0 && i < samples; ++i) {
    if (!std::isfinite(interleaved[i])) {
      const int channel = static_cast<int>(i % impl_->info.channels);
      throw InputError(impl_->path, "frame " + std::to_string(impl_->position + i / impl_->info.channels) +
                                        ", channel " + std::to_string(channel),
                       "the sample is NaN or infinite");
    }
  }
  if (n > 0) impl_->position += n;
  return n;
}

void AudioReader::Seek(int64_t frame) {
  if (sf_seek(impl_->file, frame, SEEK_SET) < 0) {
    throw InputError(impl_->path, "frame " + std::to_string(frame), "cannot seek");
  }
  impl_->position = frame;
}

}  // namespace avdet
