// The reference models' jobs (`avdet train`, `avdet predict`), in
// avdet::models (libtorch):
//   - TrainTeacher: the training pairs of a dataset (models/pairs.h), a
//     teacher trained on them (models/teacher.h), one model file;
//   - PredictTeacher: one heatmap per test image, <out>/<scene>/<stem>.npy
//     (float32 probabilities, the teacher's h x w cells), the files
//     `avdet baseline heatmap --heatmaps OUT` and the tables manifest's
//     "heatmaps" read.
// Outputs are written atomically: the model file through a temporary
// beside it, the heatmap folder in a temporary sibling (io/output_files.h).
// A model file is replaced only when it is an avdet model; the heatmap
// folder only when it is new, empty or an earlier avdet output.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "avdet/models/pairs.h"
#include "avdet/models/teacher.h"

namespace avdet {

struct TrainTeacherOptions {
  models::PairSetOptions pairs;  // the dataset, inputs and labels
  models::TrainOptions train;    // epochs, batches, seed, threads
  int embedding = 64;            // the feature space's dimension C, 1..1024
  std::string out;               // the model file to write

  bool IsValid(std::string* error) const;  // an output, and the parts' own IsValid
};

struct TrainTeacherResult {
  size_t pairs = 0;
  int positives = 0;
  double loss = 0;  // the last epoch's mean
  std::string metadata;  // as written into the model
};

// Throws InputError for bad input (before anything is written) and
// std::invalid_argument for invalid options; `progress` after every epoch.
TrainTeacherResult TrainTeacher(const TrainTeacherOptions& options,
                                const std::function<void(const models::EpochProgress&)>& progress = {});

struct PredictTeacherOptions {
  std::string model;      // a file TrainTeacher wrote
  std::string dataset;    // a dataset root (train/ and test/)
  std::string out;        // the heatmap folder
  std::vector<int> channels;     // when set: must be the model's microphones
  std::optional<double> snr_db;  // noise on the test audio; none: the model's own (none when trained clean)
  FrameTimeOptions times;        // the images' times
  std::vector<std::string> only; // only these test keys; empty: all
  int threads = 0;               // libtorch's threads; 0: hardware threads

  bool IsValid(std::string* error) const;
};

struct PredictTeacherResult {
  size_t heatmaps = 0;
  std::string folder;
};

PredictTeacherResult PredictTeacher(const PredictTeacherOptions& options);

}  // namespace avdet
