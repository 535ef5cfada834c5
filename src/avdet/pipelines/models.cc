#include "avdet/pipelines/models.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <stdexcept>

#include "avdet/core/error.h"
#include "avdet/io/atomic_file.h"
#include "avdet/io/coco_reader.h"
#include "avdet/io/coco_writer.h"
#include "avdet/io/image_keys.h"
#include "avdet/io/json_text.h"
#include "avdet/io/npy_writer.h"
#include "avdet/io/output_files.h"

namespace avdet {
namespace {

namespace fs = std::filesystem;

// `out` may be replaced: absent, or an avdet model of either kind.
void RefuseForeignModel(const std::string& out) {
  std::error_code ec;
  if (!fs::exists(out, ec)) return;
  if (fs::is_directory(out, ec)) throw InputError(out, "", "is a folder; --out names the model file to write");
  try {
    (void)models::ModelKind(out);
  } catch (const InputError&) {
    throw InputError(out, "", "exists and is not an avdet model: not replaced (remove it or choose another --out)");
  }
}

std::string List(const std::vector<int>& v) {
  std::string s;
  for (const int k : v) s += (s.empty() ? "" : ",") + std::to_string(k);
  return s;
}

void CheckChannels(const std::string& model, const std::vector<int>& trained, const std::vector<int>& asked) {
  if (!asked.empty() && asked != trained) {
    throw InputError(model, "", "was trained on microphones " + List(trained) + ", not " + List(asked) + " as asked");
  }
}

// What a prediction job's options share: a model, a dataset, an output
// (`missing_output` says what is missing, nullptr when there is one), the
// threads, and the microphones and SNR asked for.
bool ValidPrediction(const std::string& model, const std::string& dataset, const char* missing_output, int threads,
                     const std::vector<int>& channels, std::optional<double> snr_db, std::string* error) {
  if (model.empty()) return Invalid(error, "a model file is required (--model)");
  if (dataset.empty()) return Invalid(error, "a dataset is required (--dataset)");
  if (missing_output) return Invalid(error, missing_output);
  if (threads < 0 || threads > 64) return Invalid(error, "threads: expected 0 to 64");
  models::InputOptions probe;
  if (!channels.empty()) probe.channels = channels;
  probe.snr_db = snr_db;
  return probe.IsValid(error);
}

// A ground-truth set of the frames' keys and sizes (no boxes), for reading results against.
GroundTruthSet FrameSet(const models::PairSet& frames) {
  std::vector<ImageInfo> images;
  for (size_t i = 0; i < frames.size(); ++i) {
    ImageInfo info;
    info.key = frames.keys[i];
    info.scene = SceneOfKey(info.key);
    info.width = frames.widths[i];
    info.height = frames.heights[i];
    images.push_back(info);
  }
  GroundTruthSet gt;
  gt.Assign(std::move(images), std::vector<std::vector<Detection>>(frames.size()));
  return gt;
}

}  // namespace

size_t WriteResultsFile(const std::string& path, const models::PairSet& frames,
                        const std::vector<std::vector<Detection>>& boxes) {
  std::vector<CocoResult> results;
  for (size_t i = 0; i < frames.size(); ++i) {
    for (const Detection& d : boxes[i]) results.push_back({frames.keys[i], 1, d.box, d.score});
  }
  WriteCocoResultsFile(path, results);
  return results.size();
}

void WriteHeatmapFiles(const std::string& dir, const models::PairSet& inputs, const std::vector<cv::Mat>& maps) {
  for (size_t i = 0; i < maps.size(); ++i) {
    const fs::path file = PathInside(dir, inputs.keys[i], ".npy");
    fs::create_directories(file.parent_path());
    WriteFileAtomically(file.string(), NpyFloat32(maps[i].rows, maps[i].cols, maps[i].ptr<float>()));
  }
}

std::vector<std::vector<Detection>> HeatmapBoxesOf(const std::vector<cv::Mat>& maps, const models::PairSet& inputs,
                                                   const baselines::HeatmapOptions& options) {
  std::vector<std::vector<Detection>> boxes(maps.size());
  for (size_t i = 0; i < maps.size(); ++i) {
    boxes[i] = baselines::HeatmapBoxes(maps[i], cv::Size(inputs.widths[i], inputs.heights[i]), options);
  }
  return boxes;
}

std::string TeacherMetadata(const TrainTeacherOptions& options, const models::PairSet& pairs,
                            const models::Teacher& teacher, double loss) {
  nlohmann::json meta;
  meta["kind"] = "teacher";
  meta["dataset"] = fs::absolute(options.pairs.dataset).lexically_normal().string();
  meta["recordings"] = pairs.recordings;
  meta["labels"] = options.pairs.oracle ? "oracle (labels.txt)" : "volume heuristic";
  meta["heuristic"] = {{"positive_fraction", options.pairs.heuristic.positive_fraction},
                       {"negative_fraction", options.pairs.heuristic.negative_fraction}};
  meta["pairs"] = pairs.size();
  meta["positives"] = pairs.positives();
  meta["channels"] = options.pairs.input.channels;
  meta["snr_db"] = options.pairs.input.snr_db ? nlohmann::json(*options.pairs.input.snr_db) : nlohmann::json(nullptr);
  meta["embedding"] = options.embedding;
  meta["train"] = {{"epochs", options.train.epochs},
                   {"batch_size", options.train.batch_size},
                   {"learning_rate", options.train.learning_rate},
                   {"seed", options.train.seed},
                   {"threads", models::ResolveThreads(options.train.threads)},
                   {"cross_negatives", options.train.cross_negatives},
                   {"same_recording_negatives", options.train.same_recording_negatives},
                   {"calibrate", options.train.calibrate},
                   {"shift", options.train.shift},
                   {"unshifted_epochs", options.train.unshifted_epochs},
                   {"restarts", options.train.restarts},
                   {"plateau_ratio", options.train.plateau_ratio}};
  meta["final_loss"] = loss;
  meta["audio_only_loss"] = teacher.audio_only_loss();
  meta["attempt_losses"] = teacher.attempt_losses();
  meta["calibration_shift"] = teacher.calibration_shift();
  return JsonText(meta);
}

std::string StudentMetadata(const TrainStudentOptions& options, const models::PairSet& frames,
                            const TrainStudentResult& result) {
  nlohmann::json meta;
  meta["kind"] = "student";
  meta["input"] = options.student.input == models::StudentInput::kImage ? "image" : "audio";
  meta["dataset"] = fs::absolute(options.dataset).lexically_normal().string();
  meta["recordings"] = frames.recordings;
  meta["teacher_boxes"] = fs::absolute(options.teacher_boxes).lexically_normal().string();
  meta["min_teacher_score"] = options.min_teacher_score;
  meta["frames"] = result.frames;
  meta["frames_with_boxes"] = result.frames_with_boxes;
  meta["boxes"] = result.boxes;
  meta["channels"] = options.input.channels;
  meta["audio_features"] = std::string(NameOf(models::kAudioFeatureNames, options.input.audio_features));
  meta["snr_db"] = options.input.snr_db ? nlohmann::json(*options.input.snr_db) : nlohmann::json(nullptr);
  meta["grid"] = {options.student.grid_rows, options.student.grid_cols};
  meta["head"] = options.student.head == models::StudentHead::kFlat      ? "flat"
                 : options.student.head == models::StudentHead::kSpatial ? "spatial"
                 : options.student.input == models::StudentInput::kImage ? "spatial"
                                                                         : "flat";
  meta["calibration_shift"] = result.calibration_shift;
  meta["train"] = {{"epochs", options.train.epochs},
                   {"batch_size", options.train.batch_size},
                   {"learning_rate", options.train.learning_rate},
                   {"seed", options.train.seed},
                   {"threads", models::ResolveThreads(options.train.threads)}};
  meta["final_loss"] = result.loss;
  return JsonText(meta);
}

bool TrainTeacherOptions::IsValid(std::string* error) const {
  if (out.empty()) return Invalid(error, "a model file to write is required (--out)");
  if (embedding < 1 || embedding > 1024) return Invalid(error, "embedding: expected 1 to 1024");
  if (pairs.input.audio_features != models::AudioFeatures::kSpectrogram) {
    return Invalid(error, models::kTeacherReadsSpectrograms);
  }
  return pairs.IsValid(error) && train.IsValid(error);
}

TrainTeacherResult TrainTeacher(const TrainTeacherOptions& options,
                                const std::function<void(const models::EpochProgress&)>& progress) {
  if (std::string error; !options.IsValid(&error)) throw std::invalid_argument(error);
  models::UseThreads(options.train.threads);  // --threads, before the first parallel region
  RefuseOutputOverInput(options.out, {options.pairs.dataset});
  RefuseForeignModel(options.out);
  const models::PairSet pairs = models::LoadTrainingPairs(options.pairs);
  models::Teacher teacher(options.pairs.input, options.embedding, options.train.seed);
  TrainTeacherResult result;
  result.pairs = pairs.size();
  result.positives = pairs.positives();
  result.loss = teacher.Train(pairs, options.train, progress);
  result.calibration_shift = teacher.calibration_shift();
  result.attempt_losses = teacher.attempt_losses();
  result.audio_only_loss = teacher.audio_only_loss();
  result.metadata = TeacherMetadata(options, pairs, teacher, result.loss);
  teacher.Save(options.out, result.metadata);
  return result;
}

bool PredictTeacherOptions::IsValid(std::string* error) const {
  baselines::HeatmapOptions post = heatmap;
  post.dir = "(in memory)";  // the heatmaps are the model's, not files
  return ValidPrediction(model, dataset,
                         out.empty() && boxes.empty()
                             ? "a heatmap folder (--out) or a boxes file (--boxes) to write is required"
                             : nullptr,
                         threads, channels, snr_db, error) &&
         post.IsValid(error) && times.IsValid(error);
}

PredictTeacherResult PredictTeacher(const PredictTeacherOptions& options) {
  if (std::string error; !options.IsValid(&error)) throw std::invalid_argument(error);
  models::UseThreads(options.threads);  // --threads, before the first parallel region
  if (!options.out.empty()) RefuseOutputOverInput(options.out, {options.model, options.dataset});
  if (!options.boxes.empty()) RefuseOutputOverInput(options.boxes, {options.model, options.dataset});
  // The boxes file inside the heatmap folder would go with the folder's swap.
  RefuseOverlappingOutputs({{"--out", options.out, /*folder=*/true}, {"--boxes", options.boxes}});
  const models::Teacher teacher = models::Teacher::Load(options.model);
  models::InputOptions input = teacher.input();
  CheckChannels(options.model, input.channels, options.channels);
  if (options.snr_db) input.snr_db = options.snr_db;
  if (!options.out.empty()) RefuseForeignFolder(options.out);
  models::PairSet inputs;
  if (options.train_frames) {
    models::PairSetOptions o;
    o.dataset = options.dataset;
    o.input = input;
    o.all_frames = true;
    o.times = options.times;
    inputs = models::LoadTrainingPairs(o);
  } else {
    inputs = models::LoadTestInputs(options.dataset, input, options.times, options.only);
  }
  const std::vector<cv::Mat> maps = teacher.Heatmaps(inputs, options.threads);
  PredictTeacherResult result;
  result.heatmaps = maps.size();
  if (!options.boxes.empty()) {
    result.boxes = WriteResultsFile(options.boxes, inputs, HeatmapBoxesOf(maps, inputs, options.heatmap));
  }
  if (!options.out.empty()) {
    OutputFolder folder(options.out, "predict teacher");
    WriteHeatmapFiles(folder.work(), inputs, maps);
    folder.Commit();
    result.folder = folder.path();
  }
  return result;
}

bool TrainStudentOptions::IsValid(std::string* error) const {
  if (dataset.empty()) return Invalid(error, "a dataset is required (--dataset)");
  if (teacher_boxes.empty()) return Invalid(error, "the teacher's boxes on the training frames are required (--teacher-boxes)");
  if (out.empty()) return Invalid(error, "a model file to write is required (--out)");
  if (!(min_teacher_score >= 0 && min_teacher_score <= 1)) {
    return Invalid(error, "min teacher score: expected a number in [0, 1]");
  }
  if (student.input == models::StudentInput::kImage && input.audio_features != models::AudioFeatures::kSpectrogram) {
    return Invalid(error, "audio features gcc-phat: the image student reads no audio (--input image)");
  }
  return input.IsValid(error) && student.IsValid(error) && train.IsValid(error) && times.IsValid(error);
}

TrainStudentResult TrainStudent(const TrainStudentOptions& options,
                                const std::function<void(const models::EpochProgress&)>& progress) {
  if (std::string error; !options.IsValid(&error)) throw std::invalid_argument(error);
  models::UseThreads(options.train.threads);  // --threads, before the first parallel region
  RefuseOutputOverInput(options.out, {options.dataset, options.teacher_boxes});
  RefuseForeignModel(options.out);
  const bool image = options.student.input == models::StudentInput::kImage;
  models::PairSetOptions o;
  o.dataset = options.dataset;
  o.input = options.input;
  o.all_frames = true;
  o.with_images = image;
  o.with_spectra = !image;
  o.times = options.times;
  const models::PairSet frames = models::LoadTrainingPairs(o);
  // The teacher's boxes, by the frames' keys (an image the frames lack is an error).
  const GroundTruthSet keys = FrameSet(frames);
  const PredictionSet teacher = ReadCocoResults(options.teacher_boxes, keys);
  std::vector<std::vector<Box>> boxes(frames.size());
  TrainStudentResult result;
  for (size_t i = 0; i < frames.size(); ++i) {
    for (const Detection& d : teacher.BoxesOf(i)) {
      if (d.score >= options.min_teacher_score) boxes[i].push_back(d.box);
    }
    result.boxes += boxes[i].size();
    result.frames_with_boxes += boxes[i].empty() ? 0 : 1;
  }
  if (result.boxes == 0) {
    throw InputError(options.teacher_boxes, "", "holds no box scored at least " + std::to_string(options.min_teacher_score).substr(0, 4) +
                                                    " for the training frames of " + options.dataset +
                                                    " (expected `avdet predict teacher --train-frames --boxes`)");
  }
  models::Student student(options.input, options.student, options.train.seed);
  result.frames = frames.size();
  result.loss = student.Train(frames, boxes, options.train, progress);
  result.calibration_shift = student.calibration_shift();
  result.metadata = StudentMetadata(options, frames, result);
  student.Save(options.out, result.metadata);
  return result;
}

bool PredictStudentOptions::IsValid(std::string* error) const {
  return ValidPrediction(model, dataset, out.empty() ? "a results file to write is required (--out)" : nullptr, threads,
                         channels, snr_db, error) &&
         predict.IsValid(error) && times.IsValid(error);
}

PredictStudentResult PredictStudent(const PredictStudentOptions& options) {
  if (std::string error; !options.IsValid(&error)) throw std::invalid_argument(error);
  models::UseThreads(options.threads);  // --threads, before the first parallel region
  RefuseOutputOverInput(options.out, {options.model, options.dataset});
  const models::Student student = models::Student::Load(options.model);
  models::InputOptions input = student.input();
  CheckChannels(options.model, input.channels, options.channels);
  if (options.snr_db) input.snr_db = options.snr_db;
  const models::PairSet inputs = models::LoadTestInputs(options.dataset, input, options.times, options.only);
  const std::vector<std::vector<Detection>> boxes = student.Predict(inputs, options.predict, options.threads);
  PredictStudentResult result;
  result.images = inputs.size();
  result.boxes = WriteResultsFile(options.out, inputs, boxes);
  return result;
}

}  // namespace avdet
