// The baseline and tuning jobs (`avdet baseline NAME`, `avdet tune NAME`).
//
// RunBaselineJob: a baseline (baselines/baseline.h) over the frames of a
// source, written as COCO results JSON with string image keys (atomically;
// never over one of the frames or side inputs it reads, nor a file of the
// kinds it reads from its input folders).
//
// RunTuneJob: a grid search of a baseline's parameters for the best AP@0.1
// (coco) on one split of a dataset's test images. Each axis is
// from, from + step, ... up to `to` (with a tolerance of 1e-9 steps), at most
// kMaxTuneValues values; every point of the grid is a full run, its values
// set with BaselineOptions::Set (so types and ranges are those of --set).
// The best point is the first with the highest AP (ties keep the earlier).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "avdet/baselines/baseline.h"

namespace avdet {

struct BaselineJobOptions {
  baselines::FrameSource source;
  baselines::BaselineOptions baseline;
  std::string out;  // the results JSON to write

  bool IsValid(std::string* error) const;
};

struct BaselineJobResult {
  baselines::BaselineRun run;
  std::vector<std::string> skipped;  // test images without an earlier frame: no boxes
  size_t boxes = 0;                  // over all frames
};

// `progress(done, total)` and `warn(line)` may be empty; `warn` also
// receives the skipped images, before the run.
BaselineJobResult RunBaselineJob(const BaselineJobOptions& options,
                                 const std::function<void(size_t, size_t)>& progress = {},
                                 const std::function<void(const std::string&)>& warn = {});

// The most values of one tuning axis.
inline constexpr int kMaxTuneValues = 200;

struct TuneAxis {
  std::string name;  // a parameter of the baseline (BaselineOptions::Parameters)
  double from = 0, to = 0, step = 1;
  std::vector<double> Values() const;
};

struct TuneJobOptions {
  baselines::FrameSource source;       // a dataset (its test images are scored)
  baselines::BaselineOptions baseline; // the point every axis starts from
  std::vector<TuneAxis> axes;
  std::string gt;      // ground truth; empty: the dataset's test split
  std::string splits;  // a splits file; empty: one split "full"
  std::string split = "full";  // the split whose AP@0.1 is maximised

  // A dataset source, one axis or more, each finite with from <= to, step > 0,
  // at most kMaxTuneValues values, naming a parameter of the baseline.
  bool IsValid(std::string* error) const;
};

struct TunePoint {
  std::vector<double> values;  // per axis
  double ap = 0;               // AP@0.1 on the split (0 when undefined)
};

struct TuneJobResult {
  std::vector<TunePoint> points;  // the grid, the first axis fastest
  size_t best = 0;                // index into points
};

TuneJobResult RunTuneJob(const TuneJobOptions& options);

}  // namespace avdet
