// The reference models' jobs (`avdet train`, `avdet predict`), in
// avdet::models (libtorch):
//   - TrainTeacher: the training pairs of a dataset (models/pairs.h), a
//     teacher trained on them (models/teacher.h), one model file;
//   - PredictTeacher: one heatmap per test image, <out>/<scene>/<stem>.npy
//     (float32 probabilities, the teacher's h x w cells), the files
//     `avdet baseline heatmap --heatmaps OUT` and the tables manifest's
//     "heatmaps" read; or, on the training frames, the boxes of those
//     heatmaps (the paper's post-processing) as COCO results, the student's
//     targets;
//   - TrainStudent: every training frame with the teacher's boxes, a
//     student trained on them (models/student.h), one model file;
//   - PredictStudent: COCO results for the test images.
// Outputs are written atomically: the model file through a temporary
// beside it, the heatmap folder in a temporary sibling (io/output_files.h).
// A model file is replaced only when it is an avdet model; the heatmap
// folder only when it is new, empty or an earlier avdet output.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "avdet/baselines/heatmap.h"
#include "avdet/models/pairs.h"
#include "avdet/models/student.h"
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
  double calibration_shift = 0;  // subtracted from the heatmap's offset b (TrainOptions::calibrate)
  std::vector<double> attempt_losses;  // each attempt's final loss; more than one: restarted (TrainOptions::restarts)
  double audio_only_loss = 0;    // models::AudioOnlyLoss of the pairs
  std::string metadata;  // as written into the model
};

// Throws InputError for bad input (before anything is written) and
// std::invalid_argument for invalid options; `progress` after every epoch.
TrainTeacherResult TrainTeacher(const TrainTeacherOptions& options,
                                const std::function<void(const models::EpochProgress&)>& progress = {});

struct PredictTeacherOptions {
  std::string model;      // a file TrainTeacher wrote
  std::string dataset;    // a dataset root (train/ and test/); a train directory with train_frames
  std::string out;        // the heatmap folder ("" with `boxes`: none)
  std::string boxes;      // COCO results of the heatmaps' boxes ("": none); one of out, boxes
  bool train_frames = false;  // every training frame (models/pairs.h) instead of the test images
  baselines::HeatmapOptions heatmap;  // the boxes' post-processing (its dir is unused)
  std::vector<int> channels;     // when set: must be the model's microphones
  std::optional<double> snr_db;  // noise on the test audio; none: the model's own (none when trained clean)
  FrameTimeOptions times;        // the images' times
  std::vector<std::string> only; // only these test keys; empty: all
  int threads = 0;               // libtorch's threads; 0: hardware threads

  bool IsValid(std::string* error) const;
};

struct PredictTeacherResult {
  size_t heatmaps = 0;
  size_t boxes = 0;
  std::string folder;  // "" without out
};

PredictTeacherResult PredictTeacher(const PredictTeacherOptions& options);

// The default least score of a teacher box that a student learns
// (TrainStudentOptions::min_teacher_score; the main job's students too).
inline constexpr double kMinTeacherScore = 0.9;

struct TrainStudentOptions {
  std::string dataset;        // a dataset root or train directory
  models::InputOptions input; // microphones and sizes (the image's with the image input)
  models::StudentOptions student;
  models::TrainOptions train{.epochs = 60, .batch_size = 32};  // (cross_negatives unused)
  std::string teacher_boxes;  // COCO results for the training frames (PredictTeacher with train_frames)
  // The least score a teacher box needs to be a target, [0, 1]. The
  // teacher's boxes are its heatmap regions scored by their peaks; on the
  // default synthetic dataset a region peaking at 0.9 or more is a vehicle
  // 86% of the time, one peaking in [0.5, 0.9) 1% of the time (it lights
  // dusk scenes' building tops when the audio is loud), so the students
  // learn the confident boxes only, as self-training keeps its confident
  // pseudo-labels (docs/models.md, "Students that learn their teacher").
  // 0.5: every box the teacher's post-processing gives (the paper).
  double min_teacher_score = kMinTeacherScore;
  FrameTimeOptions times;
  std::string out;            // the model file

  bool IsValid(std::string* error) const;
};

struct TrainStudentResult {
  size_t frames = 0;
  size_t frames_with_boxes = 0;
  size_t boxes = 0;
  double loss = 0;
  double calibration_shift = 0;  // subtracted from the objectness logits (models/student.h F1Threshold)
  std::string metadata;
};

TrainStudentResult TrainStudent(const TrainStudentOptions& options,
                                const std::function<void(const models::EpochProgress&)>& progress = {});

struct PredictStudentOptions {
  std::string model;    // a file TrainStudent wrote
  std::string dataset;  // a dataset root
  std::string out;      // COCO results JSON
  std::vector<int> channels;     // when set: must be the model's microphones
  std::optional<double> snr_db;  // noise on the test audio; none: the model's own
  models::StudentPredictOptions predict;
  FrameTimeOptions times;
  std::vector<std::string> only;
  int threads = 0;

  bool IsValid(std::string* error) const;
};

struct PredictStudentResult {
  size_t images = 0;
  size_t boxes = 0;
};

PredictStudentResult PredictStudent(const PredictStudentOptions& options);

// What the jobs write, shared with the main job (pipelines/reproduce_models.h):
// COCO results of boxes per input (returns their count); the heatmaps as
// <dir>/<key>.npy; the paper's post-processing of heatmaps at each input's
// image size.
size_t WriteResultsFile(const std::string& path, const models::PairSet& frames,
                        const std::vector<std::vector<Detection>>& boxes);
void WriteHeatmapFiles(const std::string& dir, const models::PairSet& inputs, const std::vector<cv::Mat>& maps);
std::vector<std::vector<Detection>> HeatmapBoxesOf(const std::vector<cv::Mat>& maps, const models::PairSet& inputs,
                                                   const baselines::HeatmapOptions& options);

// The metadata JSON a model file records (what TrainTeacher and
// TrainStudent write; shared with the main job, which trains in memory).
std::string TeacherMetadata(const TrainTeacherOptions& options, const models::PairSet& pairs,
                            const models::Teacher& teacher, double loss);
std::string StudentMetadata(const TrainStudentOptions& options, const models::PairSet& frames,
                            const TrainStudentResult& result);

}  // namespace avdet
