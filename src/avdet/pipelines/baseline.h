// The baseline and tuning jobs (`avdet baseline NAME`, `avdet tune NAME`).
//
// RunBaselineJob: a baseline (baselines/baseline.h) over the frames of a
// source, written as COCO results JSON with string image keys (atomically;
// never over one of the frames or side inputs it reads, nor a file of the
// kinds it reads from its input folders). srp-phat reads audio instead of
// frames: a dataset's train/<scene>.wav for each test image of the scene
// (RunSrpPhatBaseline).
//
// RunTuneJob: a grid search of a baseline's parameters for the best AP@0.1
// (coco) on one part of the scored images, the chosen point then reported
// on another part (AP@0.1/0.2/0.3 and CD), so that its figures are not
// those it was chosen on. Each axis is
// from, from + step, ... up to `to` (with a tolerance of 1e-9 steps), at most
// kMaxTuneValues values, the grid (their product) at most kMaxTunePoints
// points; every point of the grid is a full run, its values
// set with BaselineOptions::Set (so types and ranges are those of --set).
// The best point is the first with the highest AP (ties keep the earlier).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "avdet/baselines/baseline.h"
#include "avdet/metrics/evaluation.h"

namespace avdet {

struct BaselineJobOptions {
  baselines::FrameSource source;
  baselines::BaselineOptions baseline;
  std::string out;  // the results JSON to write

  // An output, the baseline's options, and a dataset for srp-phat.
  bool IsValid(std::string* error) const;
};

// srp-phat over the test images of a dataset in the published layout:
// for each planned image <scene>/<stem>, its time from the names of
// train/<scene>/eval/cam0_rectified/ (as the heuristic and the spectrograms
// take it: the first frame at the recording's start), the `window` seconds
// of train/<scene>.wav centred on that time plus `delay` (clamped to the
// recording; zeros past its ends), their steered power over the array of
// options.array or else train/<scene>/scene.json (audio/srp_phat.h) and
// its boxes (baselines/srp_phat.h). Throws InputError for a missing or bad
// array file, a recording whose channel count is not the array's
// microphone count, an image whose size is not the camera's, a test image
// without its frame, or an image time outside the recording.
baselines::BaselineRun RunSrpPhatBaseline(const baselines::FramePlan& plan, const std::string& dataset,
                                          const baselines::SrpPhatOptions& options,
                                          const std::function<void(size_t, size_t)>& progress = {});

// The baseline of `options` over `plan`, made from `source`: RunBaseline,
// or RunSrpPhatBaseline on source.dataset for srp-phat.
baselines::BaselineRun RunBaselineOnSource(const baselines::FramePlan& plan, const baselines::FrameSource& source,
                                           const baselines::BaselineOptions& options,
                                           const std::function<void(size_t, size_t)>& progress = {},
                                           const std::function<void(const std::string&)>& warn = {});

struct BaselineJobResult {
  baselines::BaselineRun run;
  // Frames without an earlier frame to compare with (each sequence's first
  // for framediff, flow, detector+flow and bgsub): no boxes, by construction.
  std::vector<std::string> skipped;
  size_t boxes = 0;  // over all frames
  // Frames of the source that get no prediction by construction: `skipped`
  // and bgsub's warm-up frames (run.warmup). Scoring is not changed by it:
  // a frame with ground truth and no prediction counts its vehicles as
  // missed, as any frame without boxes does.
  size_t no_prediction = 0;
};

// `progress(done, total)` and `warn(line)` may be empty; `warn` also
// receives the skipped test images of the dataset layout, before the run.
BaselineJobResult RunBaselineJob(const BaselineJobOptions& options,
                                 const std::function<void(size_t, size_t)>& progress = {},
                                 const std::function<void(const std::string&)>& warn = {});

// The most values of one tuning axis.
inline constexpr int kMaxTuneValues = 200;
// The most points of a grid (the product of its axes' values): each is a
// full run of the baseline over the tuned frames, so that a grid of a few
// axes of many values would run for days.
inline constexpr long long kMaxTunePoints = 10000;

struct TuneAxis {
  std::string name;  // a parameter of the baseline (BaselineOptions::Parameters)
  double from = 0, to = 0, step = 1;
  std::vector<double> Values() const;
};

struct TuneJobOptions {
  baselines::FrameSource source;       // frames, a video or a dataset
  baselines::BaselineOptions baseline; // the point every axis starts from
  std::vector<TuneAxis> axes;
  std::string gt;      // ground truth; empty: the dataset's test split (needed for frames and videos)
  std::string splits;  // a splits file, for split names in tune_on / report_on
  // The images the grid is scored on, and those the chosen point is
  // reported on: a split of `splits` by name (every ground-truth image in
  // it, as `avdet score` counts them), or image keys separated by commas.
  // Empty: the images with ground truth that the plan boxes (test images
  // without a partner frame left out), in the plan's order, the first half
  // for tune_on, the second for report_on.
  std::string tune_on, report_on;
  // Another sequence to report on (a frames folder, a video or a dataset):
  // the chosen point runs on it and is scored on `report_gt` (empty: the
  // dataset's test split; needed for frames and videos), on the images of
  // report_on there (empty: every image the plan boxes), while tune_on,
  // empty, is every scored image of `source`. Unset: both parts come from
  // `source` as above.
  baselines::FrameSource report_source;
  std::string report_gt;
  bool ReportsElsewhere() const {
    return !report_source.frames.empty() || !report_source.dataset.empty() || !report_source.video.empty();
  }
  std::string preset_out;  // non-empty: the chosen point as a preset file (written atomically)

  // A source (frames and videos with gt), one axis or more, each finite
  // with from <= to, step > 0, at most kMaxTuneValues values, naming a
  // parameter of the baseline; at most kMaxTunePoints points in all.
  bool IsValid(std::string* error) const;

  // The points of the grid (the product of the axes' values; 0 when an
  // axis has none, saturated past kMaxTunePoints).
  long long GridPoints() const;
};

struct TunePoint {
  std::vector<double> values;  // per axis
  double ap = 0;               // AP@0.1 on the split (0 when undefined)
};

struct TuneJobResult {
  std::vector<TunePoint> points;  // the grid, the first axis fastest
  size_t best = 0;                // index into points
  std::string tune_on, report_on;  // what each part was, in words
  size_t tune_images = 0, report_images = 0;
  // The chosen point on the report part: AP@0.1, 0.2, 0.3 and CD (split "report").
  EvaluationResult report;
  BaselinePreset preset;  // the chosen point, every parameter of the baseline
};

// What a grid will take: the points, the frame pairs each runs, and once
// the first point has run its seconds and the whole grid's estimate
// (points times the first's seconds); before that both are -1.
struct TuneEstimate {
  long long points = 0;
  size_t pairs = 0;
  double first_s = -1;
  double total_s = -1;
};

// `estimate` (may be empty) is called twice: before the first point (the
// count) and after it (the time).
TuneJobResult RunTuneJob(const TuneJobOptions& options, const std::function<void(const TuneEstimate&)>& estimate = {});

}  // namespace avdet
