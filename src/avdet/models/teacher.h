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

// Why a teacher refuses a GCC-PHAT input: its audio encoder reads the
// stacked spectrograms only (the paper's AV-Det).
inline constexpr const char* kTeacherReadsSpectrograms =
    "audio features gcc-phat: the teacher reads spectrograms only (the GCC-PHAT input is the student's, "
    "`avdet train student --audio-features gcc-phat`)";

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
  // The cross Negative's image drawn from the Negative pairs of the
  // Positive's own recording (any Negative pair where it has none), instead
  // of the batch's Negatives. With a static camera the two images differ in
  // the vehicle alone, so the background of a scene cannot stand for its
  // loud audio (docs/models.md, "Boxes that fit": a teacher that lit a
  // scene's fixed trees whenever its audio was loud).
  bool same_recording_negatives = true;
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
  // A training that ends on eq. (2)'s audio-only plateau has not learned
  // from the images (AudioOnlyLoss): its final loss is above
  // `plateau_ratio` x that loss. It is trained again from new initial
  // weights and a new batch order (drawn from the seed), at most `restarts`
  // times; the attempt with the lowest final loss is kept. Only with cross
  // Negatives (without them the audio alone reaches a loss of 0).
  int restarts = 2;             // 0..10
  double plateau_ratio = 0.9;   // (0, 1]

  bool IsValid(std::string* error) const;
};

// The offset that calibration subtracts from b: the threshold on the
// pairs' maximum logits (label 1 Positive, 0 Negative) with the largest
// Youden's J (the share of Positives at or above it plus the share of
// Negatives below it, minus 1), at the middle of the widest gap between
// sorted logits where J is largest (first such run of gaps); 0 when no
// threshold gives J > 0 or either class is missing.
double CalibrationShift(const std::vector<double>& max_logits, const std::vector<int>& labels);

// Eq. (2)'s loss of the best heatmap that ignores the image, over
// `positives` Positive and `negatives` Negative pairs with cross Negatives:
// each Positive audio also stands over a Negative image, so a maximum that
// depends on the audio alone is at best 1/2 for the 2 x positives pairs of
// Positive audio (log 2 each) and 0 for the Negatives:
// 2 p log 2 / (2 p + n). 0 when either count is 0.
double AudioOnlyLoss(size_t positives, size_t negatives);

struct EpochProgress {
  int epoch = 0;          // 1-based
  int epochs = 0;
  double loss = 0;        // the epoch's mean loss
  double samples_per_s = 0;
  int attempt = 0;        // the teacher's: 0 the first training, k the k-th restart
};

// The kind of the avdet model file at `path`: "teacher" or "student";
// throws InputError naming it when it is not an avdet model.
std::string ModelKind(const std::string& path);

// The thread count `threads` stands for (0: hardware threads, at most 64).
int ResolveThreads(int threads);

// libtorch's (and so OpenMP's) thread count set to ResolveThreads(threads)
// for the rest of the process, before a job loads or computes anything:
// otherwise libtorch's first parallel region (loading a model's weights)
// would start as many threads as OMP_NUM_THREADS says, whatever --threads
// says. The job's own scopes (TorchThreads) then return to this count.
void UseThreads(int threads);

class Teacher {
 public:
  // An untrained teacher for `input` with a `embedding`-dimensional
  // feature space (1..1024), weights drawn from `seed`.
  Teacher(const InputOptions& input, int embedding, uint64_t seed);
  ~Teacher();
  Teacher(Teacher&&) noexcept;
  Teacher& operator=(Teacher&&) noexcept;

  // Trains on `pairs` (their input options must match this teacher's);
  // `progress` (may be empty) after each epoch of each attempt. Returns the
  // kept attempt's last epoch's mean loss (TrainOptions::restarts).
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
  // The last Train's restarts (TrainOptions::restarts), the final loss of
  // each attempt in order, and the audio-only loss they were held against.
  int restarts() const;
  const std::vector<double>& attempt_losses() const;
  double audio_only_loss() const;

 private:
  struct Impl;
  explicit Teacher(std::unique_ptr<Impl> impl);
  // The public constructor with the image encoder's padding chosen
  // (teacher_net.h; false: zeros, as model files before it were trained).
  Teacher(const InputOptions& input, int embedding, uint64_t seed, bool replicate_padding);
  // One training of the weights held, from the batch order of `attempt`;
  // returns its last epoch's mean loss.
  double TrainAttempt(const PairSet& pairs, const TrainOptions& options, int attempt,
                      const std::function<void(const EpochProgress&)>& progress);
  std::unique_ptr<Impl> impl_;
};

}  // namespace avdet::models
