// The reference AV-Det teacher (Sec. III-A): trained on Positive and
// Negative image / spectrogram pairs (models/pairs.h), it predicts a
// heatmap per image, which `avdet baseline heatmap` and the tables turn
// into boxes with the paper's post-processing (clip at 0.5, connected
// regions). The networks are in models/teacher_net.h (libtorch stays out of
// this header).
//
// Training: Adam (learning rate `learning_rate`), mini-batches of
// `batch_size` pairs drawn without replacement in an order shuffled each
// epoch (core/random.h, seeded), eq. (2) as the loss. Seeded: the same seed,
// data and thread count give the same weights.
//
// Model file: a libtorch archive (torch::serialize) holding the weights,
// "avdet.kind" = "teacher" and "avdet.metadata", a JSON document with the
// input options, the training options and the dataset trained on.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "avdet/models/pairs.h"

namespace avdet::models {

struct TrainOptions {
  int epochs = 40;             // passes over the pairs, 1..10000
  int batch_size = 16;         // pairs per step (before the cross Negatives), 1..4096
  double learning_rate = 1e-3; // Adam's, (0, 1]
  uint64_t seed = 1;           // of the initial weights and the batch order
  int threads = 0;             // libtorch's intra-op threads; 0: one per hardware thread (at most 64)
  // Each Positive pair's audio also paired with a Negative pair's image of
  // the same batch, as one more Negative pair (docs/models.md: without
  // them eq. (2) is minimised by the audio alone).
  bool cross_negatives = true;
  // After the last epoch, move the heatmap's offset b so that P = 0.5, the
  // post-processing's clip, separates the training pairs' heatmap maxima
  // best (CalibrationShift): eq. (2) asks max P >= 0.5 of Positives and
  // < 0.5 of Negatives, and a training that ranks them apart but ends off
  // that point would box nothing (or everything) at 0.5.
  bool calibrate = true;
  // Each training image shifted by a random whole number of input pixels,
  // at most this many along each axis (the edge repeated), drawn per pair
  // and step from the seed; 0: off. On by default: it takes away the static
  // scenes' fixed background as a cue, so the teacher learns what a vehicle
  // looks like, which a handheld camera needs (docs/models.md, "The
  // handheld scene": 2 chosen over 0 to 4 on the default dataset).
  int shift = 2;
  // Epochs trained before the shift starts (0..epochs); the fixed
  // background lets the first epochs leave eq. (2)'s audio-only plateau.
  int unshifted_epochs = 10;

  bool IsValid(std::string* error) const;
};

// The offset that calibration subtracts from b: the threshold on the
// pairs' maximum logits (label 1 Positive, 0 Negative) with the largest
// Youden's J (the share of Positives at or above it plus the share of
// Negatives below it, minus 1), at the middle of the widest gap between
// sorted logits where J is largest (first such run of gaps); 0 when no
// threshold gives J > 0 or either class is missing.
double CalibrationShift(const std::vector<double>& max_logits, const std::vector<int>& labels);

struct EpochProgress {
  int epoch = 0;          // 1-based
  int epochs = 0;
  double loss = 0;        // the epoch's mean loss
  double samples_per_s = 0;
};

// The kind of the avdet model file at `path`: "teacher" or "student";
// throws InputError naming it when it is not an avdet model.
std::string ModelKind(const std::string& path);

// The thread count `threads` stands for (0: hardware threads, at most 64).
int ResolveThreads(int threads);

class Teacher {
 public:
  // An untrained teacher for `input` with a `embedding`-dimensional
  // feature space (1..1024), weights drawn from `seed`.
  Teacher(const InputOptions& input, int embedding, uint64_t seed);
  ~Teacher();
  Teacher(Teacher&&) noexcept;
  Teacher& operator=(Teacher&&) noexcept;

  // Trains on `pairs` (their input options must match this teacher's);
  // `progress` (may be empty) after each epoch. Returns the last epoch's
  // mean loss.
  double Train(const PairSet& pairs, const TrainOptions& options,
               const std::function<void(const EpochProgress&)>& progress = {});

  // The heatmap P (probabilities, CV_32F, h x w cells) of every pair.
  std::vector<cv::Mat> Heatmaps(const PairSet& inputs, int threads = 0) const;

  // Writes the model file atomically, with `metadata` (a JSON object) as
  // "avdet.metadata"; throws OutputError.
  void Save(const std::string& path, const std::string& metadata) const;
  // Reads a model file; throws InputError naming it when it is not a
  // teacher written by Save.
  static Teacher Load(const std::string& path);

  const InputOptions& input() const;
  int embedding() const;
  const std::string& metadata() const;  // as saved ("{}" before)
  // The offset the last Train's calibration subtracted from b (0 without).
  double calibration_shift() const;

 private:
  struct Impl;
  explicit Teacher(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace avdet::models
