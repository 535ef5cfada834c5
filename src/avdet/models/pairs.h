// The inputs of the reference models: image / spectrogram pairs of a
// dataset in the published layout, decoded and resized once, in memory,
// without libtorch.
//
// Dataset: either the dataset's root (train/ and test/ beside each other,
// as published and as `avdet synth` writes it) or a train directory alone
// (<scene>.wav, <scene>/eval/cam0_rectified, labels.txt). Training pairs are
// the train frames of every recording, less the frames that are test images
// (same scene and file stem under test/), labelled
//   - by the volume heuristic (audio/heuristic.h): Positive and Negative
//     pairs, Inconclusive left out (Sec. III-B);
//   - or, with `oracle`, by labels.txt: every frame, Positive where a moving
//     vehicle is present (the paper's Oracle row).
// Inputs of one pair:
//   - the image, resized (area averaging) to image_width x image_height,
//     RGB, values (v / 255 - 0.5) / 0.25, planar (3 x H x W);
//   - per chosen microphone k, the 16-bit spectrogram snippet
//     <scene>/eval/spec<k>-1.0/<stem>.png (audio/spectrogram.h: 512 x 128,
//     row 0 the highest frequency), resized (area averaging) to
//     spec_bins x spec_frames and scaled to [0, 1] (value / 65535); planar
//     (channels x bins x frames). With `snr_db`, the snippets are instead
//     computed from <scene>.wav with white noise at that SNR (the `avdet
//     noise` definition: per channel sigma from the recording's power,
//     seeded per recording), and the heuristic labels too are measured on
//     the noisy audio (Sec. V-D). With `spectra_from_audio` (and no SNR)
//     they are computed from <scene>.wav without noise: the values of the
//     snippets `avdet spectrograms` writes, without writing them;
//   - with audio_features kGccPhat, after those K planes the GCC-PHAT maps
//     of every pair i < j of the chosen microphones (audio/gcc_phat.h: P =
//     K (K - 1) / 2 maps of spec_bins lags over [-gcc_max_delay_ms,
//     +gcc_max_delay_ms] x spec_frames columns, in [0, 1]), always computed
//     from <scene>.wav (with the SNR's noise when snr_db is set), whatever
//     spectra_from_audio says.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "avdet/audio/gcc_phat.h"
#include "avdet/audio/heuristic.h"
#include "avdet/audio/spectrogram.h"
#include "avdet/audio/volume.h"
#include "avdet/core/enum_names.h"
#include "avdet/io/image_sequence.h"

namespace avdet::models {

// The most pixels a model input may have per image or per spectrogram
// channel (so that a command line cannot ask for an allocation of any size).
inline constexpr int kMaxModelSide = 2048;

// The most input floats a set may hold in memory (4 GiB): a dataset and
// input sizes that need more are refused before the memory is taken.
inline constexpr size_t kMaxPairFloats = size_t{1} << 30;

// What the audio input holds: the stacked spectrograms, or the
// spectrograms followed by the GCC-PHAT map of every microphone pair.
enum class AudioFeatures { kSpectrogram, kGccPhat };
inline constexpr EnumName<AudioFeatures> kAudioFeatureNames[] = {{AudioFeatures::kSpectrogram, "spectrogram"},
                                                                 {AudioFeatures::kGccPhat, "gcc-phat"}};

// How inputs are built: shared by the teacher and the student.
struct InputOptions {
  std::vector<int> channels = {0, 1, 2, 3, 4, 5};  // microphones (0-based), 1..16 of them, distinct
  int image_width = 150;    // pixels, 8..kMaxModelSide
  int image_height = 50;    // pixels, 8..kMaxModelSide
  int spec_bins = 64;       // spectrogram rows after resizing, 4..kMaxModelSide
  int spec_frames = 32;     // spectrogram columns after resizing, 4..kMaxModelSide
  std::optional<double> snr_db;  // white noise at this SNR; none: the published snippets
  bool spectra_from_audio = false;  // compute the snippets from the recording (implied by snr_db)
  uint64_t noise_seed = 0;       // of the noise (per recording r: DeriveSeed(noise_seed, r))
  AudioFeatures audio_features = AudioFeatures::kSpectrogram;  // kGccPhat: at least 2 microphones
  double gcc_max_delay_ms = 0.4;  // the GCC maps' lag range, (0, 100] ms

  bool IsValid(std::string* error) const;
  // The audio planes per input: K, or with kGccPhat K + K (K - 1) / 2.
  size_t audio_channels() const;
};

// The GCC-PHAT options of an input's maps (spec_bins lags, spec_frames columns).
GccPhatOptions GccOptionsOf(const InputOptions& input);

// Which frames a training set holds.
struct PairSetOptions {
  std::string dataset;         // root or train directory (above)
  InputOptions input;
  bool oracle = false;         // labels.txt instead of the heuristic
  bool all_frames = false;     // every frame, unlabelled (overrides oracle)
  bool with_images = true;     // decode the images (false: `images` stays empty)
  bool with_spectra = true;    // read the spectrograms (false: `spectra` stays empty)
  FrameTimeOptions times;      // the images' times (their names' timestamps by default)
  VolumeOptions volume;        // the heuristic's volume
  HeuristicOptions heuristic;  // its shares (15% / 15%)

  bool IsValid(std::string* error) const;
};

// Pairs in memory, planar float32.
struct PairSet {
  InputOptions input;
  std::vector<std::string> keys;  // "<scene>/<stem>"
  std::vector<float> images;      // keys.size() x 3 x image_height x image_width
  std::vector<float> spectra;     // keys.size() x audio_channels() x spec_bins x spec_frames
  std::vector<int> labels;        // 1 Positive, 0 Negative (labelled training sets only)
  std::vector<int> widths, heights;  // each image's own size in pixels
  std::vector<std::string> recordings;  // the recordings read

  size_t size() const { return keys.size(); }
  size_t image_floats() const { return 3 * static_cast<size_t>(input.image_width) * input.image_height; }
  size_t audio_channels() const { return input.audio_channels(); }
  size_t spec_floats() const { return audio_channels() * static_cast<size_t>(input.spec_bins) * input.spec_frames; }
  int positives() const;
};

// The training pairs (or, with all_frames, every training frame). Throws InputError naming the file for bad input
// (a missing snippet names it and the command that writes it; a dataset
// without a Positive or without a Negative pair names the dataset) and
// std::invalid_argument for invalid options.
PairSet LoadTrainingPairs(const PairSetOptions& options);

// The test images of a dataset root (test/<scene>/img_*.jpg) with their
// spectrograms (the train frame of the same stem), in key order; `only`
// restricts them to some keys (empty: every test image).
PairSet LoadTestInputs(const std::string& dataset, const InputOptions& input, const FrameTimeOptions& times = {},
                       const std::vector<std::string>& only = {});

// `set` with only the spectrogram channels of `channels` (each one of
// set.input.channels), in that order, and with GCC-PHAT maps the maps of
// their pairs (a pair whose order is reversed has its lag rows reversed:
// R_ji(tau) = R_ij(-tau)); keys, images and labels kept.
// Throws std::invalid_argument when a channel is not in the set.
PairSet SelectChannels(const PairSet& set, const std::vector<int>& channels);

// The controls of an audio student (Table II: does the student use the
// audio?), inputs that carry no information on where the vehicle is:
//   - ConstantAudio: every audio plane of every input set to that plane's
//     mean over the whole set (one value per plane: what the student can
//     learn is the teacher's boxes' prior alone);
//   - OtherRecordingsAudio: the audio of each input replaced by that of
//     another recording at the same place in its sequence: the inputs of
//     recording r (in the set's key order, recordings taken in order of
//     first appearance) take those of recording (r + 1) mod R, the j-th
//     input of r the (j mod n)-th of the n inputs of that recording. The
//     audio is real (loud, quiet, the array's channels) but heard elsewhere.
// Keys, images, labels and sizes are kept. OtherRecordingsAudio throws
// std::invalid_argument for a set of fewer than two recordings.
PairSet ConstantAudio(const PairSet& set);
PairSet OtherRecordingsAudio(const PairSet& set);

// The channel lists the paper's 1-, 2-, 4- and 6-channel variants use
// (docs/models.md): {0}, {0, 3}, {0, 1, 3, 4}, {0, ..., 5}; others: none.
std::vector<int> ChannelsForCount(int count);

}  // namespace avdet::models
