// The tables job (`avdet tables`): Table I or Table II from an experiment
// manifest (report/paper_tables.h), with bootstrap intervals, beside the
// published figures, and precision-recall curves; written as one folder:
//   table.md, table.tex, table.csv, table.json
//   pr_<split>_iou<t>.png / .svg / .tex / .csv   (with curves; CurveFileStem)
//   <row>.heatmap_boxes.json   the boxes of each row given as heatmaps,
//                              from the paper's post-processing at the
//                              ground truth's image sizes
//   <row>.baseline.json        the boxes of each baseline row, the baseline
//                              run on the manifest's frames with the row's
//                              preset
// The folder replaces `out` only when complete; `out` is never one of the
// manifest's inputs.
#pragma once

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

  bool IsValid(std::string* error) const;
};

// Runs the job; throws InputError for bad inputs and std::invalid_argument
// for invalid options, before anything is written.
PaperTable RunTablesJob(const TablesJobOptions& options);

// The files of the job for a manifest already in memory, into `dir` (an
// existing folder the caller commits); what `avdet reproduce` shares.
PaperTable WriteTableFiles(Manifest manifest, const TablesJobOptions& options, const std::string& dir);

// The name of a split's precision-recall files at `iou`, without their
// extension: "pr_<split>_iou<t>", the split's "/", "%" and control
// characters written as %XX (two hex digits), so that every split name
// makes one file name in the folder (never a path) and two never make the
// same one.
std::string CurveFileStem(const std::string& split, double iou);

// The manifest's input files, for RefuseOutputOverInput.
std::vector<std::string> ManifestInputs(const Manifest& manifest);

}  // namespace avdet
