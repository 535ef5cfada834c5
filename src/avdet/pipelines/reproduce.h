// The main job (`avdet reproduce`): the synthetic dataset, every baseline,
// the reference models (where libtorch is found), Tables I and II with
// bootstrap intervals beside the paper's figures, the volume heuristic and
// the SNR sweep with the models' AP@0.1, linked from one index; into one
// folder:
//   dataset/      the synthetic dataset (synth/dataset_writer.h)
//   predictions/  <baseline>.json, COCO results of each baseline on dataset/test
//                 (srp-phat.json: Table II's audio-only row)
//   models/       the reference models, their heatmaps and boxes
//                 (pipelines/reproduce_models.h)
//   splits.json   the paper's splits (results/splits/freiburg.json)
//   table1/       Table I, the tables job (pipelines/tables.h)
//   table2/       Table II, the students (with the models or --row)
//   heuristic/    the heuristic job on dataset/train (pipelines/heuristic.h)
//   snr/          the SNR sweep on dataset/train, 3 seeds (1 with quick), and
//                 the 6-channel teacher's AP@0.1 at 0, 40, 80 dB and clean
//                 (pipelines/snr_sweep.h)
//   table1/errors.{json,md}, table2/errors.{json,md}
//                 every row's error breakdown per split (metrics/errors.h),
//                 the parked vehicles as static ones
//   figures/      the 6-channel teacher's qualitative figure (Fig. 5:
//                 teacher-6ch.png/.svg, images it finds every vehicle in and
//                 its worst ones; teacher-6ch-worst.png/.svg, the six images
//                 that lose the most AP), pipelines/draw.h
//   index.md      links to all of it, and the tables in Markdown
//   index.html    the report page of the 6-channel teacher (pipelines/report_page.h),
//                 linking the rest
// `out` must be new, empty or an earlier avdet output (never anything
// else); each part is replaced whole as it is done. A row given in `rows`
// replaces the model's.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "avdet/pipelines/heuristic.h"
#include "avdet/pipelines/snr_sweep.h"
#include "avdet/report/paper_tables.h"
#include "avdet/synth/dataset_writer.h"

namespace avdet {

// Table I's AV-Det rows, in order.
inline constexpr const char* kAvDetRows[] = {"AV-Det 6-channel Oracle", "AV-Det 1-channel", "AV-Det 2-channel",
                                             "AV-Det 4-channel", "AV-Det 6-channel"};

// Table II's student rows, in order: the paper's spectrogram students, the
// 6-channel student's controls (kStudentControlRows), the students on
// spectrograms and GCC-PHAT maps (kGccStudentRows) and the GCC-PHAT
// student's control, the RGB student. Beyond the paper (no published
// figure; docs/models.md): the GCC-PHAT rows and the controls.
inline constexpr const char* kStudentRows[] = {"Student 1-channel",
                                               "Student 2-channel",
                                               "Student 4-channel",
                                               "Student 6-channel",
                                               "Student 6-channel (constant input)",
                                               "Student 6-channel (other recording's audio)",
                                               "Student 2-channel (GCC-PHAT)",
                                               "Student 4-channel (GCC-PHAT)",
                                               "Student 6-channel (GCC-PHAT)",
                                               "Student 6-channel (GCC-PHAT, other recording's audio)",
                                               "Student RGB Image"};
inline constexpr const char* kGccStudentRows[] = {"Student 2-channel (GCC-PHAT)", "Student 4-channel (GCC-PHAT)",
                                                  "Student 6-channel (GCC-PHAT)"};
// The controls (models/pairs.h ConstantAudio, OtherRecordingsAudio): the
// 6-channel students fed an input that says nothing of where the vehicle
// is, trained and scored as the others; not with `quick`.
inline constexpr const char* kStudentControlRows[] = {"Student 6-channel (constant input)",
                                                      "Student 6-channel (other recording's audio)",
                                                      "Student 6-channel (GCC-PHAT, other recording's audio)"};
// Table II's classical audio-only row, after the students (beyond the
// paper: no published figure): the srp-phat baseline (docs/baselines.md).
inline constexpr const char* kSrpPhatRow = "SRP-PHAT (audio only)";

inline constexpr size_t kMaxReproduceSeeds = 100;

// The seeds of `--seeds SPEC`: a count N (1 to kMaxReproduceSeeds: first,
// first + 1, ..., first + N - 1) or a comma-separated list of distinct seeds
// (at least two). Throws std::invalid_argument naming what is wrong.
std::vector<uint64_t> ParseModelSeeds(const std::string& spec, uint64_t first);

// The reference models' epochs (docs/models.md: chosen by measurement on
// the default dataset).
struct ModelEpochs {
  int teacher = 40;        // the teachers on the heuristic's pairs, the Fig. 4 teachers too
  int oracle = 12;         // the Oracle: 2,400 training frames against 724 pairs, so about the steps of 40
  int student = 20;        // the students on spectrograms (2,400 training frames)
  int quick_student = 10;  // the 6-channel student with quick (within the 2 minutes quick is for)
  int image_student = 10;  // the RGB image student

  bool IsValid(std::string* error) const;  // each 1..10000
};

// The reference models' part of the job (pipelines/reproduce_models.h, in
// avdet::models where libtorch is found): what it is asked and what it
// gives back. Paths in the result are relative to `out`.
struct ModelStageRequest {
  std::string dataset;  // the synthetic dataset's root
  std::string out;      // an existing folder to write into
  bool quick = false;   // only the 6-channel teacher and student
  int threads = 1;      // models trained at once, each on one libtorch thread
  // Of every model's weights and batch order: each model row is trained
  // once per seed; the first seed's files keep their ids, the others' end in
  // "-seed<S>" (teacher-6ch-seed2.pt, ...). The Fig. 4 teachers train with
  // the first seed only.
  std::vector<uint64_t> seeds = {1};
  // The least score of a teacher box the students learn
  // (TrainStudentOptions::min_teacher_score in pipelines/models.h).
  double min_teacher_score = 0.9;
  ModelEpochs epochs;
  std::vector<double> snr_db = {0.0, 40.0, 80.0};  // Fig. 4's SNRs, a teacher trained at each (not with quick)
  const std::atomic<bool>* stop = nullptr;  // when set: stop at the next epoch (the job failed elsewhere)
};

struct ModelStageResult {
  std::vector<std::pair<std::string, std::string>> teachers;  // (Table I row, heatmap folder)
  std::vector<std::pair<std::string, std::string>> students;  // (Table II row, COCO results)
  // The same rows of every seed after the first (ModelStageRequest::seeds).
  struct SeedFiles {
    uint64_t seed = 0;
    std::vector<std::pair<std::string, std::string>> teachers, students;
  };
  std::vector<SeedFiles> other_seeds;
  // (SNR trained and tested at, none: clean; COCO results of the 6-channel teacher's boxes)
  std::vector<std::pair<std::optional<double>, std::string>> snr;
  std::vector<std::string> models;  // one line per model: its file, inputs, epochs, loss, seconds
};

using ModelStage =
    std::function<ModelStageResult(const ModelStageRequest&, const std::function<void(const std::string&)>&)>;

struct ReproduceOptions {
  std::string out = "out/reproduce";  // the folder to write
  uint64_t seed = 1;                  // of the dataset and the bootstrap
  // The synthetic dataset's size, by default synth::DatasetOptions' (the
  // paper's nine scenes, two handheld, a minute each).
  int scenes = synth::DatasetOptions{}.scenes;
  int dynamic_scenes = synth::DatasetOptions{}.dynamic_scenes;
  double minutes = synth::DatasetOptions{}.minutes;
  // The reference models' seeds (ModelStageRequest::seeds): empty, `seed`
  // alone; more than one, every model row reports the spread over them
  // (report/paper_tables.h, SeedSpread). Distinct, at most kMaxReproduceSeeds.
  std::vector<uint64_t> model_seeds;
  // (row name, COCO results file): predictions of an AV-Det or student row
  // (one of kAvDetRows, kStudentRows) on the synthetic test split.
  std::vector<std::pair<std::string, std::string>> rows;
  int threads = 0;        // 0: one per hardware thread
  int resamples = 1000;   // bootstrap resamples, 1..kMaxResamples
  bool quick = false;     // the models: only the 6-channel teacher and student; the SNR sweep: one noise seed
  bool models = true;     // train the reference models where they are built (false: AV-Det rows from `rows` only)
  ModelEpochs epochs;     // theirs

  // Row names known and their files readable, threads >= 0, resamples in range.
  bool IsValid(std::string* error) const;
};

struct ReproduceResult {
  PaperTable table;             // Table I
  PaperTable students;          // Table II
  std::vector<std::string> models;  // the reference models trained: one line each (none without them)
  HeuristicJobResult heuristic;
  SnrSweepJobResult sweep;
  std::string index;            // the path of index.md
  std::string page;             // the path of index.html ("" without the 6-channel teacher's boxes)
  std::vector<std::string> figures;  // the figures written
  std::vector<std::pair<std::string, std::string>> predictions;  // (baseline label, file under out)
};

// Runs the job; `progress` (may be empty) receives one line per step;
// `models` (may be empty: the models are not built) trains the reference
// models when options.models is set. Every option is checked before
// anything is written.
ReproduceResult RunReproduce(const ReproduceOptions& options,
                             const std::function<void(const std::string&)>& progress = {},
                             const ModelStage& models = {});

}  // namespace avdet
