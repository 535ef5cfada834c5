// The reference audio student (Sec. III-C): a single-stage detector on the
// stacked spectrograms (or on the image: the paper's "Student RGB Image"
// row), trained on the boxes the teacher predicted for the training frames
// (never the annotations). Networks and loss: models/student_net.h.
//
// Targets: each teacher box, as fractions of its image, is assigned to the
// grid cell holding its centre (when two share a cell, the larger box);
// the cell's objectness target is 1 and its box targets are the centre's
// offsets within the cell and the width and height. Frames without a
// teacher box are all-background examples.
//
// Prediction: every cell whose objectness probability is at least
// `min_score` gives a box (scaled to the image's size, clipped to it),
// scored by that probability; boxes overlapping a higher-scored one by IoU
// > `nms_iou` are dropped (OpenCV's NMSBoxes); at most `max_boxes` per
// image.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "avdet/core/box.h"
#include "avdet/models/pairs.h"
#include "avdet/models/teacher.h"

namespace avdet::models {

enum class StudentInput { kAudio, kImage };

// The network's head (student_net.h): kAuto is the spatial head for the
// image input and the flat head for audio.
enum class StudentHead { kAuto, kFlat, kSpatial };

struct StudentOptions {
  StudentInput input = StudentInput::kAudio;
  int grid_rows = 4;   // cells over the image's height, 1..64
  int grid_cols = 12;  // cells over its width, 1..64
  StudentHead head = StudentHead::kAuto;

  bool IsValid(std::string* error) const;
};

// Calibration (TrainOptions::calibrate, after the last epoch): the
// student predicts every training frame (every cell, min score 0, NMS at
// IoU 0.5, at most 100 boxes per frame, as `Predict` does), each frame's
// boxes in score order are matched to its teacher boxes at IoU >= 0.1
// (the loosest of the tables' thresholds; each teacher box matched once),
// and the score threshold with the largest F1 (2 TP / (2 TP + FP + FN),
// over all frames) becomes the objectness logits' zero: its logit is
// subtracted from the objectness offsets, so that a score of 0.5, where
// CD counts a box, is the operating point of best F1 on the training
// frames. The focal loss alone leaves an audio student's scores under 0.5
// (its alpha of 0.25, and a position the audio cannot pin to one cell),
// so that CD rested on 1 to 3 test images. No shift when the frames hold
// no teacher box. Scores keep their order, so AP changes only through
// `min_score` and NMS.
//
// F1Threshold: the cut of `logits` (label 1 a true positive, 0 a false
// one) with the largest F1 = 2 TP / (cut size + positives), `positives`
// the number of actual positives (< 0: the count of labels 1), at the
// middle of the gap between the last logit in the cut and the next (1
// below the lowest when the cut holds every logit); only cuts between
// distinct logits; the first (highest) such cut. 0 when there is no
// positive or no logit.
double F1Threshold(const std::vector<double>& logits, const std::vector<int>& labels, double positives = -1);

struct StudentPredictOptions {
  double min_score = 0.05;  // [0, 1]
  double nms_iou = 0.5;     // (0, 1]
  int max_boxes = 100;      // per image, 1..10000

  bool IsValid(std::string* error) const;
};

class Student {
 public:
  Student(const InputOptions& input, const StudentOptions& options, uint64_t seed);
  ~Student();
  Student(Student&&) noexcept;
  Student& operator=(Student&&) noexcept;

  // Trains on `frames` (every training frame, images or spectra as the
  // input needs) with `boxes[i]`, the teacher's boxes of frame i in its
  // pixels (frames.widths/heights). Returns the last epoch's mean loss.
  double Train(const PairSet& frames, const std::vector<std::vector<Box>>& boxes, const TrainOptions& options,
               const std::function<void(const EpochProgress&)>& progress = {});

  // Boxes per input, in each image's pixels.
  std::vector<std::vector<Detection>> Predict(const PairSet& inputs, const StudentPredictOptions& options,
                                              int threads = 0) const;

  void Save(const std::string& path, const std::string& metadata) const;
  static Student Load(const std::string& path);

  const InputOptions& input() const;
  const StudentOptions& options() const;  // head resolved (never kAuto)
  const std::string& metadata() const;
  // The last Train's calibration shift of the objectness logits (0 without).
  double calibration_shift() const;

 private:
  struct Impl;
  explicit Student(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace avdet::models
