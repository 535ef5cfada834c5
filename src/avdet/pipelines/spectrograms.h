// The spectrogram job (`avdet spectrograms`): for every recording of a
// dataset in the published train layout (<scene>.wav with its images in
// <scene>/eval/cam0_rectified), the per-image snippets the published
// dataset ships and the paper's student reads:
//   <scene>/eval/spec<k>-<window>/<image>.png   16-bit spectrogram of
//                                              microphone k (audio/spectrogram.h)
//   <scene>/eval/wav<k>-<window>/<image>.wav    the snippet itself, mono
//                                              32-bit float WAV
// for k = 0 .. channels - 1 (the recording's channel order) and <window>
// the snippet length in seconds with one decimal ("1.0"). Each folder is
// built in a temporary sibling and put in place when the recording is done;
// a folder of that name that avdet did not write is refused, never
// replaced. Audio is read one snippet at a time: memory does not grow with
// the recording.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "avdet/audio/spectrogram.h"
#include "avdet/io/image_sequence.h"
#include "avdet/synth/dataset_writer.h"

namespace avdet {

struct SpectrogramJobOptions {
  std::string dataset;              // the train layout (as `avdet heuristic --dataset`)
  SpectrogramOptions spectrogram;   // the transform
  FrameTimeOptions times;           // the images' times (their names' timestamps by default)
  std::vector<int> channels;        // microphones (0-based); empty: every channel
  bool wav = true;                  // write the waveform snippets too

  bool IsValid(std::string* error) const;  // a dataset, channels >= 0, the transform's and times' IsValid
};

struct SpectrogramJobResult {
  size_t recordings = 0;
  size_t images = 0;   // per channel
  size_t files = 0;    // written, PNG and WAV
  std::vector<std::string> folders;  // every folder written
};

// Throws InputError for bad inputs (naming the file) and
// std::invalid_argument for invalid options, before anything is written;
// `progress(done, total)` counts images over all recordings (may be empty).
SpectrogramJobResult RunSpectrogramJob(const SpectrogramJobOptions& options,
                                       const std::function<void(size_t, size_t)>& progress = {});

// `avdet synth --spectrograms`: the synthetic dataset with the snippets of
// `snippets` (its dataset is ignored: the new dataset's train/), written
// whole before the dataset is put in place.
std::vector<synth::SceneSummary> WriteSyntheticDatasetWithSnippets(
    const synth::DatasetOptions& dataset, const SpectrogramJobOptions& snippets,
    const std::function<void(const std::string&)>& progress = {});

}  // namespace avdet
