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

struct StudentOptions {
  StudentInput input = StudentInput::kAudio;
  int grid_rows = 4;   // cells over the image's height, 1..64
  int grid_cols = 12;  // cells over its width, 1..64

  bool IsValid(std::string* error) const;
};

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
  const StudentOptions& options() const;
  const std::string& metadata() const;

 private:
  struct Impl;
  explicit Student(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace avdet::models
