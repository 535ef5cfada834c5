// The tables job (`avdet tables`): Table I or Table II from an experiment
// manifest (report/paper_tables.h), with bootstrap intervals, beside the
// published figures, and precision-recall curves; written as one folder:
//   table.md, table.tex, table.csv, table.json
//   pr_<split>_iou<t>.png / .svg / .tex / .csv   (with curves; <split>: NameFileStems)
//   <row>.heatmap_boxes.json   the boxes of each row given as heatmaps,
//                              (<row>.seed<S>.heatmap_boxes.json for its
//                              other seeds)
//                              from the paper's post-processing at the
//                              ground truth's image sizes
//   <row>.baseline.json        the boxes of each baseline row, the baseline
//                              run on the manifest's frames with the row's
//                              preset
// <row> and <split> are the names' file stems (NameFileStems). The folder
// replaces `out` only when complete; `out` is never one of the
// manifest's inputs.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "avdet/report/paper_tables.h"

namespace avdet {

struct TablesJobOptions {
  std::string manifest;  // the experiment manifest (docs/tables.md)
  std::string out;       // the folder to write
  TableOptions table;    // bootstrap, evaluation, published figures, row pairs
  bool curves = true;    // write the precision-recall curves
  std::vector<std::string> curve_rows;  // the rows drawn; empty: every row with predictions
  int threads = 1;       // worker threads of the baseline rows, 1..1024
  IntervalPlacement latex_intervals = IntervalPlacement::kBelow;  // table.tex's intervals
  // Also the error breakdown of every row with predictions for every split
  // (metrics/errors.h at the first IoU threshold), as errors.json (by row,
  // then split: splits.<split>.errors of `avdet score --errors`) and
  // errors.md; with static vehicles from `static_path` where given.
  bool errors = false;
  std::string static_path;

  bool IsValid(std::string* error) const;
};

// Runs the job; throws InputError for bad inputs and std::invalid_argument
// for invalid options, before anything is written.
PaperTable RunTablesJob(const TablesJobOptions& options);

// The files of the job for a manifest already in memory, into `dir` (an
// existing folder the caller commits); what `avdet reproduce` shares.
PaperTable WriteTableFiles(Manifest manifest, const TablesJobOptions& options, const std::string& dir);

// The file stems of names (rows that write files, splits), one per name, never two alike even
// on a file system that ignores case: the name with every byte but ASCII
// letters, digits, '-' and '_' replaced by '_', cut at kMaxNameStemBytes;
// where that is empty or equals another name's (ignoring case), followed by
// '-' and eight hex digits of the name's FNV-1a hash: "Heat A" alone is
// "Heat_A", beside "Heat_A" the two are "Heat_A-<hash>" with two hashes. A
// stem that still equals another's (ignoring case) is refused:
// InputError(file, position(i)) naming both names.
inline constexpr size_t kMaxNameStemBytes = 64;
std::vector<std::string> NameFileStems(const std::vector<std::string>& names, const std::string& file,
                                       const std::function<std::string(size_t)>& position);

// The manifest's input files, for RefuseOutputOverInput.
std::vector<std::string> ManifestInputs(const Manifest& manifest);

}  // namespace avdet
