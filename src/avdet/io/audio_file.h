// Multichannel audio files through libsndfile (WAV, W64, RF64, FLAC, ...),
// read and written in blocks of interleaved float frames, so memory does not
// depend on the length of a recording.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

namespace avdet {

// The largest sample rate and channel count a header may claim.
inline constexpr int kMaxSampleRate = 768000;
inline constexpr int kMaxChannels = 256;


enum class SampleEncoding { kPcm16, kFloat32 };

struct AudioFormat {
  int sample_rate = 44100;
  int channels = 1;
  SampleEncoding encoding = SampleEncoding::kPcm16;
  // A libsndfile format code (container | subtype) that overrides the two
  // above, to write a file in the format another one was read in; 0: WAV
  // (RF64 past 4 GB) with `encoding`.
  int sndfile_format = 0;
};

// Writes a WAV file (RF64 when it would pass 4 GB) atomically: the data
// goes to a temporary file that Close() renames over `path`. Samples are
// floats in [-1, 1]; for 16-bit PCM, samples outside are clipped by
// libsndfile and counted.
class AudioWriter {
 public:
  AudioWriter(std::string path, const AudioFormat& format, int64_t expected_frames = 0);
  ~AudioWriter();  // without Close(): removes the temporary file
  AudioWriter(const AudioWriter&) = delete;
  AudioWriter& operator=(const AudioWriter&) = delete;

  void Write(const float* interleaved, int64_t frames);
  void Close();
  int64_t clipped_samples() const { return clipped_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int64_t clipped_ = 0;
};

// Reads any file libsndfile opens; throws InputError naming the file.
class AudioReader {
 public:
  explicit AudioReader(std::string path);
  ~AudioReader();
  AudioReader(const AudioReader&) = delete;
  AudioReader& operator=(const AudioReader&) = delete;

  int sample_rate() const;
  int channels() const;
  int64_t frames() const;
  int sndfile_format() const;          // container | subtype, as libsndfile names it
  bool is_integer_format() const;      // PCM samples that can clip
  const std::string& path() const;
  // Reads up to `frames` frames into `interleaved`; returns frames read.
  int64_t Read(float* interleaved, int64_t frames);
  void Seek(int64_t frame);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace avdet
