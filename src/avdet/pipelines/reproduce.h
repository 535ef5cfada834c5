// The main job (`avdet reproduce`): the synthetic dataset, every baseline,
// Table I with bootstrap intervals beside the paper's figures, the volume
// heuristic and the SNR sweep, linked from one index; into one folder:
//   dataset/      the synthetic dataset (synth/dataset_writer.h)
//   predictions/  <baseline>.json, COCO results of each baseline on dataset/test
//   splits.json   the paper's splits (results/splits/freiburg.json)
//   table1/       the tables job (pipelines/tables.h)
//   heuristic/    the heuristic job on dataset/train (pipelines/heuristic.h)
//   snr/          the SNR sweep on dataset/train, 3 seeds (pipelines/snr_sweep.h)
//   index.md      links to all of it, and Table I in Markdown
// `out` must be new, empty or an earlier avdet output (never anything
// else); each part is replaced whole as it is done. AV-Det rows are filled
// only from `rows`.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "avdet/pipelines/heuristic.h"
#include "avdet/pipelines/snr_sweep.h"
#include "avdet/report/paper_tables.h"

namespace avdet {

// Table I's AV-Det rows, in order.
inline constexpr const char* kAvDetRows[] = {"AV-Det 6-channel Oracle", "AV-Det 1-channel", "AV-Det 2-channel",
                                             "AV-Det 4-channel", "AV-Det 6-channel"};

struct ReproduceOptions {
  std::string out = "out/reproduce";  // the folder to write
  uint64_t seed = 1;                  // of the dataset and the bootstrap
  // (row name, COCO results file): predictions of an AV-Det row (one of
  // kAvDetRows) on the synthetic test split.
  std::vector<std::pair<std::string, std::string>> rows;
  int threads = 0;        // 0: one per hardware thread
  int resamples = 1000;   // bootstrap resamples, 1..kMaxResamples

  // Row names known and their files readable, threads >= 0, resamples in range.
  bool IsValid(std::string* error) const;
};

struct ReproduceResult {
  PaperTable table;             // Table I
  HeuristicJobResult heuristic;
  SnrSweepJobResult sweep;
  std::string index;            // the path of index.md
  std::vector<std::pair<std::string, std::string>> predictions;  // (baseline label, file under out)
};

// Runs the job; `progress` (may be empty) receives one line per step.
// Every option is checked before anything is written.
ReproduceResult RunReproduce(const ReproduceOptions& options,
                             const std::function<void(const std::string&)>& progress = {});

}  // namespace avdet
