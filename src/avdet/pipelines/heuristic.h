// The volume-heuristic job (`avdet heuristic`): every recording of a dataset
// in the published train layout, or one recording with its frames, labelled
// by loudness (audio/heuristic.h), with the labels' precision where
// labels.txt is given; written as one folder:
//   heuristic.json                 the options, the overall precision, and
//                                  per recording its thresholds, counts,
//                                  precision and per-image volumes and labels
//   <recording>.heuristic.csv      image, time_s, volume, volume_ratio, label
//   <recording>.volume.png / .svg  Fig. 3: V/V0 over the time steps
// The folder is built in a temporary sibling and replaces `out` only when
// every recording is done (io/output_files.h); `out` is never one of the
// inputs.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "avdet/audio/heuristic.h"
#include "avdet/audio/volume.h"
#include "avdet/io/image_sequence.h"

namespace avdet {

// The recordings a heuristic or sweep job reads, and how it measures them.
struct AudioInputOptions {
  // Exactly one source: a dataset in the train layout (<scene>.wav,
  // <scene>/eval/cam0_rectified, labels.txt), or one recording with its
  // frames (and optionally labels).
  std::string dataset;
  std::string audio;
  std::string frames;   // with `audio`: its images, img_<number>_<timestamp>
  std::string labels;   // with `audio`: its labels.txt; empty: no precision
  int labels_base = 0;  // index of the first image in labels.txt: 0 or 1
  FrameTimeOptions times;
  VolumeOptions volume;
  HeuristicOptions heuristic;

  // One source, frames with audio, labels_base 0 or 1, and the times',
  // volumes' and heuristic's own IsValid.
  bool IsValid(std::string* error) const;
  // The files and folders read, for RefuseOutputOverInput.
  std::vector<std::string> Inputs() const;
};

// The recordings of `input` (FindRecordings for a dataset).
std::vector<RecordingInput> ResolveRecordings(const AudioInputOptions& input);

struct HeuristicJobOptions {
  AudioInputOptions input;
  std::string out;  // the folder to write

  bool IsValid(std::string* error) const;
};

struct HeuristicJobResult {
  std::vector<RecordingHeuristic> recordings;
  std::optional<HeuristicPrecision> overall;  // over the recordings with labels
};

// Runs the job; throws InputError for bad inputs and std::invalid_argument
// for invalid options, before anything is written.
HeuristicJobResult RunHeuristicJob(const HeuristicJobOptions& options);

}  // namespace avdet
