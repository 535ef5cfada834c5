// avdet train teacher, avdet predict teacher: the reference AV-Det teacher
// (docs/models.md). The jobs are pipelines/models.h; this module links
// libtorch and is loaded only for these commands.
#include <cstdio>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>

#include "avdet/cli/commands.h"
#include "avdet/io/output_files.h"
#include "avdet/pipelines/models.h"
#include "avdet/pipelines/reproduce_models.h"

namespace avdet::cli {
namespace {

// --channels 1|2|4|6 or --microphones LIST into the input's channel list.
void ResolveChannels(int count, const std::vector<int>& microphones, models::InputOptions* input) {
  if (!microphones.empty()) {
    if (count != 0) throw std::invalid_argument("give --channels or --microphones, not both");
    input->channels = microphones;
  } else if (count != 0) {
    input->channels = models::ChannelsForCount(count);
  }
}

// What a model command's line says about the inputs, before it fills the
// Options: the microphones (a count or a list), the SNR, the timestamps' unit.
struct InputArgs {
  int channels = 0;
  std::vector<int> microphones;
  std::optional<double> snr;
  std::string timestamp_unit = "auto";
};

// The microphones asked for; empty when none were named.
std::vector<int> AskedMicrophones(const InputArgs& a) {
  models::InputOptions asked;
  asked.channels.clear();
  ResolveChannels(a.channels, a.microphones, &asked);
  return asked.channels;
}

// Training: the microphones to train on, the noise.
void AddInputOptions(CLI::App* cmd, models::InputOptions* in, InputArgs* a) {
  cmd->add_option("--channels", a->channels, "microphones: 1 {0}, 2 {0,3}, 4 {0,1,3,4} or 6 {0..5} (default 6)")
      ->check(CLI::IsMember({1, 2, 4, 6}));
  cmd->add_option("--microphones", a->microphones, "0-based microphones instead of --channels")->delimiter(',');
  cmd->add_option("--snr", a->snr, "white noise on the audio at this SNR in dB (the `avdet noise` definition)")
      ->check(FiniteIn(-200, 400));
  cmd->add_option("--noise-seed", in->noise_seed, "seed of the noise")->check(Seed())->capture_default_str();
}

// Prediction: the microphones the model must have been trained on, the noise.
void AddCheckOptions(CLI::App* cmd, InputArgs* a) {
  cmd->add_option("--channels", a->channels, "check the model was trained on these microphones (1, 2, 4, 6)")
      ->check(CLI::IsMember({1, 2, 4, 6}));
  cmd->add_option("--microphones", a->microphones, "check the model's microphones")->delimiter(',');
  cmd->add_option("--snr", a->snr, "noise on the test audio (default: the model's training SNR)")
      ->check(FiniteIn(-200, 400));
}

// One progress line per epoch on stderr, unless quiet.
std::function<void(const models::EpochProgress&)> EpochLines(bool quiet) {
  return [quiet](const models::EpochProgress& p) {
    if (quiet) return;
    if (p.attempt > 0 && p.epoch == 1) {
      std::fprintf(stderr, "restart %d: the training ended on the audio-only plateau; new initial weights\n", p.attempt);
    }
    std::fprintf(stderr, "epoch %d / %d: loss %.4f, %.0f samples/s\n", p.epoch, p.epochs, p.loss, p.samples_per_s);
  };
}

struct TrainTeacherArgs {
  TrainTeacherOptions options;
  InputArgs input;
  bool quiet = false;
};

void RunTrainTeacherCommand(const TrainTeacherArgs& args) {
  TrainTeacherOptions options = args.options;
  ResolveChannels(args.input.channels, args.input.microphones, &options.pairs.input);
  options.pairs.input.snr_db = args.input.snr;
  options.pairs.times.unit = *TimestampUnitFromName(args.input.timestamp_unit);
  const TrainTeacherResult r = TrainTeacher(options, EpochLines(args.quiet));
  std::printf("wrote %s: a teacher trained on %zu pairs (%d Positive, %zu Negative), final loss %.4f",
              options.out.c_str(), r.pairs, r.positives, r.pairs - static_cast<size_t>(r.positives), r.loss);
  if (r.attempt_losses.size() > 1) {
    const size_t restarts = r.attempt_losses.size() - 1;
    std::printf(" (%zu restart%s off the audio-only plateau, %.4f; the lowest of", restarts, restarts > 1 ? "s" : "",
                r.audio_only_loss);
    for (const double l : r.attempt_losses) std::printf(" %.4f", l);
    std::printf(")");
  }
  std::printf("\n");
}

struct PredictTeacherArgs {
  PredictTeacherOptions options;
  InputArgs input;
};

void RunPredictTeacherCommand(const PredictTeacherArgs& args) {
  PredictTeacherOptions options = args.options;
  options.channels = AskedMicrophones(args.input);
  options.snr_db = args.input.snr;
  options.times.unit = *TimestampUnitFromName(args.input.timestamp_unit);
  const PredictTeacherResult r = PredictTeacher(options);
  if (!r.folder.empty()) {
    std::printf("wrote %zu heatmaps into %s (<scene>/<image>.npy; boxes: avdet baseline heatmap --heatmaps %s)\n",
                r.heatmaps, r.folder.c_str(), r.folder.c_str());
  }
  if (!options.boxes.empty()) {
    std::printf("wrote %s: %zu boxes on %zu %s\n", options.boxes.c_str(), r.boxes, r.heatmaps,
                options.train_frames ? "training frames" : "test images");
  }
}

struct TrainStudentArgs {
  TrainStudentOptions options;
  InputArgs input;
  std::string reads = "audio";
  std::string head = "auto";
  std::string features = "spectrogram";
  bool quiet = false;
};

void RunTrainStudentCommand(const TrainStudentArgs& args) {
  TrainStudentOptions options = args.options;
  ResolveChannels(args.input.channels, args.input.microphones, &options.input);
  options.input.snr_db = args.input.snr;
  options.student.input = args.reads == "image" ? models::StudentInput::kImage : models::StudentInput::kAudio;
  options.student.head = args.head == "flat"      ? models::StudentHead::kFlat
                         : args.head == "spatial" ? models::StudentHead::kSpatial
                                                  : models::StudentHead::kAuto;
  options.input.audio_features = *ValueOf(models::kAudioFeatureNames, args.features);
  options.times.unit = *TimestampUnitFromName(args.input.timestamp_unit);
  const TrainStudentResult r = TrainStudent(options, EpochLines(args.quiet));
  std::printf("wrote %s: a student trained on %zu frames (%zu with teacher boxes, %zu boxes), final loss %.4f\n",
              options.out.c_str(), r.frames, r.frames_with_boxes, r.boxes, r.loss);
}

struct PredictStudentArgs {
  PredictStudentOptions options;
  InputArgs input;
};

void RunPredictStudentCommand(const PredictStudentArgs& args) {
  PredictStudentOptions options = args.options;
  options.channels = AskedMicrophones(args.input);
  options.snr_db = args.input.snr;
  options.times.unit = *TimestampUnitFromName(args.input.timestamp_unit);
  const PredictStudentResult r = PredictStudent(options);
  std::printf("wrote %s: %zu boxes on %zu test images (COCO results)\n", options.out.c_str(), r.boxes, r.images);
}

void AddTrainOptions(CLI::App* cmd, models::TrainOptions* t) {
  cmd->add_option("--epochs", t->epochs, "passes over the training frames")->capture_default_str();
  cmd->add_option("--batch", t->batch_size, "frames per step")->capture_default_str();
  cmd->add_option("--lr", t->learning_rate, "Adam's learning rate")->capture_default_str();
  cmd->add_option("--seed", t->seed, "seed of the weights and the batch order")->check(Seed())->capture_default_str();
  cmd->add_option("--threads", t->threads, "libtorch threads (0: one per core)")->capture_default_str();
}

}  // namespace

void AddModelCommands(CLI::App& app) {
  CLI::App* train = app.add_subcommand("train", "train a reference model (docs/models.md)");
  train->require_subcommand(1);
  {
    auto args = std::make_shared<TrainTeacherArgs>();
    TrainTeacherOptions& o = args->options;
    CLI::App* cmd = train->add_subcommand("teacher", "AV-Det: image and audio encoders on Positive and Negative pairs");
    cmd->add_option("--dataset", o.pairs.dataset, "a dataset root (train/, test/) or a train directory")->required();
    cmd->add_option("--out", o.out, "the model file to write")->required();
    AddInputOptions(cmd, &o.pairs.input, &args->input);
    cmd->add_flag("--oracle", o.pairs.oracle, "label the pairs from labels.txt instead of the volume heuristic");
    cmd->add_option("--positive", o.pairs.heuristic.positive_fraction, "the loudest share labelled Positive")
        ->capture_default_str();
    cmd->add_option("--negative", o.pairs.heuristic.negative_fraction, "the quietest share labelled Negative")
        ->capture_default_str();
    cmd->add_option("--epochs", o.train.epochs, "passes over the pairs")->capture_default_str();
    cmd->add_option("--batch", o.train.batch_size, "pairs per step")->capture_default_str();
    cmd->add_option("--lr", o.train.learning_rate, "Adam's learning rate")->capture_default_str();
    cmd->add_option("--seed", o.train.seed, "seed of the weights and the batch order")->check(Seed())->capture_default_str();
    cmd->add_option("--threads", o.train.threads, "libtorch threads (0: one per core)")->capture_default_str();
    cmd->add_flag("!--no-cross-negatives", o.train.cross_negatives,
                  "eq. (2) on the dataset's pairs only (no Positive audio over Negative images)");
    cmd->add_flag("!--batch-negatives", o.train.same_recording_negatives,
                  "the cross Negatives' images from the batch (default: a Negative image of the Positive's own recording)");
    cmd->add_option("--shift", o.train.shift, "shift each training image by up to this many input pixels (0: off)")
        ->capture_default_str();
    cmd->add_option("--unshifted-epochs", o.train.unshifted_epochs, "epochs trained before --shift starts")->capture_default_str();
    cmd->add_option("--restarts", o.train.restarts, "trainings restarted from new weights when one ends on the audio-only plateau")->capture_default_str();
    cmd->add_option("--plateau-ratio", o.train.plateau_ratio, "a final loss above this share of the audio-only loss is the plateau")->capture_default_str();
    cmd->add_flag("!--no-calibration", o.train.calibrate,
                  "keep the heatmap's offset as trained (default: moved so that P = 0.5 separates the training "
                  "pairs' maxima best)");
    cmd->add_option("--embedding", o.embedding, "the feature space's dimension")->capture_default_str();
    cmd->add_option("--image-width", o.pairs.input.image_width, "the image encoder's input width")->capture_default_str();
    cmd->add_option("--image-height", o.pairs.input.image_height, "its height")->capture_default_str();
    cmd->add_option("--spec-bins", o.pairs.input.spec_bins, "spectrogram rows the audio encoder reads")->capture_default_str();
    cmd->add_option("--spec-frames", o.pairs.input.spec_frames, "spectrogram columns")->capture_default_str();
    AddFrameTimeOptions(cmd, &o.pairs.times, &args->input.timestamp_unit);
    cmd->add_flag("--quiet", args->quiet, "no progress lines");
    cmd->callback([args] { RunTrainTeacherCommand(*args); });
  }
  CLI::App* predict = app.add_subcommand("predict", "run a reference model on a dataset's test images");
  predict->require_subcommand(1);
  {
    auto args = std::make_shared<PredictTeacherArgs>();
    PredictTeacherOptions& o = args->options;
    CLI::App* cmd = predict->add_subcommand("teacher", "one heatmap per test image, <out>/<scene>/<image>.npy");
    cmd->add_option("--model", o.model, "a model file of `avdet train teacher`")->required();
    cmd->add_option("--dataset", o.dataset, "a dataset root (train/ with the audio, test/)")->required();
    cmd->add_option("--out", o.out, "the heatmap folder to write");
    cmd->add_option("--boxes", o.boxes, "also (or only) the heatmaps' boxes as COCO results (the paper's post-processing)");
    cmd->add_flag("--train-frames", o.train_frames,
                  "every training frame instead of the test images (the student's targets, with --boxes)");
    cmd->add_option("--threshold", o.heatmap.threshold, "the boxes' heatmap threshold")->check(FiniteIn(0, 1))->capture_default_str();
    AddCheckOptions(cmd, &args->input);
    cmd->add_option("--only", o.only, "only these test keys (<scene>/<image>)")->delimiter(',');
    cmd->add_option("--threads", o.threads, "libtorch threads (0: one per core)")->capture_default_str();
    AddFrameTimeOptions(cmd, &o.times, &args->input.timestamp_unit);
    cmd->callback([args] { RunPredictTeacherCommand(*args); });
  }
  {
    auto args = std::make_shared<TrainStudentArgs>();
    TrainStudentOptions& o = args->options;
    CLI::App* cmd = train->add_subcommand("student", "a detector on the spectrograms (or the image), from the teacher's boxes");
    cmd->add_option("--dataset", o.dataset, "a dataset root (train/, test/) or a train directory")->required();
    cmd->add_option("--teacher-boxes", o.teacher_boxes,
                    "COCO results for the training frames (avdet predict teacher --train-frames --boxes)")
        ->required();
    cmd->add_option("--out", o.out, "the model file to write")->required();
    cmd->add_option("--input", args->reads, "what the student reads: audio (the spectrograms) or image")
        ->check(CLI::IsMember({"audio", "image"}))
        ->capture_default_str();
    AddInputOptions(cmd, &o.input, &args->input);
    std::vector<std::string> features;
    for (const std::string_view name : NamesOf(models::kAudioFeatureNames)) features.emplace_back(name);
    cmd->add_option("--audio-features", args->features,
                    "what the audio input holds: spectrogram (the stacked spectrograms) or gcc-phat (the "
                    "spectrograms and the GCC-PHAT map of every microphone pair: the inter-channel delays)")
        ->check(CLI::IsMember(features))
        ->capture_default_str();
    cmd->add_option("--gcc-max-delay", o.input.gcc_max_delay_ms,
                    "the GCC-PHAT maps' lags span +-this many ms (the synthetic array: 0.26 ms across)")
        ->check(FiniteIn(1e-6, 100))
        ->capture_default_str();
    AddTrainOptions(cmd, &o.train);
    cmd->add_option("--grid-rows", o.student.grid_rows, "cells over the image's height")->capture_default_str();
    cmd->add_option("--grid-cols", o.student.grid_cols, "cells over its width")->capture_default_str();
    cmd->add_option("--min-teacher-score", o.min_teacher_score,
                    "the least score a teacher box needs to be a target (0.5: every box of the teacher's post-processing)")
        ->check(CLI::Range(0.0, 1.0))
        ->capture_default_str();
    cmd->add_option("--head", args->head,
                    "the network's head: flat (the audio's), spatial (per cell, the image's) or auto (by --input)")
        ->check(CLI::IsMember({"auto", "flat", "spatial"}))
        ->capture_default_str();
    cmd->add_flag("!--no-calibration", o.train.calibrate,
                  "keep the objectness offsets as trained (default: moved so that a score of 0.5 is the training "
                  "cells' best F1)");
    cmd->add_option("--spec-bins", o.input.spec_bins, "spectrogram rows the encoder reads")->capture_default_str();
    cmd->add_option("--spec-frames", o.input.spec_frames, "spectrogram columns")->capture_default_str();
    AddFrameTimeOptions(cmd, &o.times, &args->input.timestamp_unit);
    cmd->add_flag("--quiet", args->quiet, "no progress lines");
    cmd->callback([args] { RunTrainStudentCommand(*args); });
  }
  {
    auto args = std::make_shared<PredictStudentArgs>();
    PredictStudentOptions& o = args->options;
    CLI::App* cmd = predict->add_subcommand("student", "COCO results for the test images");
    cmd->add_option("--model", o.model, "a model file of `avdet train student`")->required();
    cmd->add_option("--dataset", o.dataset, "a dataset root (train/ with the audio, test/)")->required();
    cmd->add_option("--out", o.out, "the COCO results file to write")->required();
    AddCheckOptions(cmd, &args->input);
    cmd->add_option("--min-score", o.predict.min_score, "the lowest box score kept")->check(FiniteIn(0, 1))->capture_default_str();
    cmd->add_option("--nms-iou", o.predict.nms_iou, "boxes overlapping a better one beyond this IoU are dropped")
        ->check(FiniteIn(1e-6, 1))
        ->capture_default_str();
    cmd->add_option("--only", o.only, "only these test keys (<scene>/<image>)")->delimiter(',');
    cmd->add_option("--threads", o.threads, "libtorch threads (0: one per core)")->capture_default_str();
    AddFrameTimeOptions(cmd, &o.times, &args->input.timestamp_unit);
    cmd->callback([args] { RunPredictStudentCommand(*args); });
  }
}

}  // namespace avdet::cli

// Temporaries of this module's commands go to the program's registry.
extern "C" __attribute__((visibility("default"))) void avdet_use_temporary_registry(
    const avdet::TemporaryRegistryHooks* hooks) {
  avdet::UseTemporaryRegistry(*hooks);
}

// The main job's reference models, for the media module's `reproduce`.
extern "C" __attribute__((visibility("default"))) void avdet_reproduce_models(
    const avdet::ModelStageRequest* request, const std::function<void(const std::string&)>* progress,
    avdet::ModelStageResult* result) {
  *result = avdet::RunReproduceModels(*request, *progress);
}

// The entry point avdet's main looks up in this module.
extern "C" __attribute__((visibility("default"))) void avdet_add_model_commands(CLI::App* app) {
  avdet::cli::AddModelCommands(*app);
}
