// The paper's baselines by name, run over a frame plan (frame_source.h):
// framediff, flow, detector, detector+flow, heatmap, bgsub; and srp-phat,
// which reads a dataset's audio instead of frames (srp_phat.h; run by
// pipelines/baseline.h, RunBaselineJob). Each writes COCO
// results JSON with string image keys, which `avdet score` reads.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "avdet/baselines/bgsub.h"
#include "avdet/baselines/camera_motion.h"
#include "avdet/baselines/detector.h"
#include "avdet/baselines/flow.h"
#include "avdet/baselines/frame_source.h"
#include "avdet/baselines/framediff.h"
#include "avdet/baselines/heatmap.h"
#include "avdet/baselines/srp_phat.h"
#include "avdet/io/baseline_preset.h"
#include "avdet/io/coco_writer.h"

namespace avdet::baselines {

enum class BaselineKind { kFrameDiff, kFlow, kDetector, kDetectorFlow, kHeatmap, kBgSub, kSrpPhat };
std::string_view BaselineName(BaselineKind kind);
std::optional<BaselineKind> BaselineFromName(std::string_view name);
std::vector<std::string_view> BaselineNames();

struct BaselineOptions {
  BaselineKind kind = BaselineKind::kFrameDiff;
  FrameDiffOptions framediff;
  FlowOptions flow;
  DetectorOptions detector;
  HeatmapOptions heatmap;
  BgSubOptions bgsub;
  SrpPhatOptions srp_phat;
  // detector+flow: keep a detector box when the mean flow magnitude inside
  // it is at least this many pixels (drops parked vehicles); reference
  // pixels at the flow's ref_height, like the flow's own sizes.
  double min_flow = 1.0;
  int threads = 1;  // worker threads, >= 1
  // The camera's motion (camera_motion.h), for the kinds that compare
  // frames (framediff, flow, detector+flow, bgsub): sets their
  // compensate_camera per sequence; `auto` measures each sequence first.
  // The kinds' own compensate_camera fields are overwritten by it.
  CameraMotionMode camera_motion = CameraMotionMode::kAuto;

  // The parameters of this kind's baseline, bound to these options (the
  // tables of framediff.h, flow.h, detector.h, heatmap.h, bgsub.h; detector+flow has
  // the detector's, the flow's and min_flow): what --set and `avdet tune`
  // may set, in the order docs/baselines.md lists them.
  std::vector<BoundParameter> Parameters();
  std::vector<BoundParameter> Parameters() const;  // for reading only
  // Sets parameter `name` after its type and range checks; false with the
  // problem in *error (an unknown name lists the baseline's parameters).
  bool Set(const std::string& name, double value, std::string* error);
  // Sets every parameter of a preset (io/baseline_preset.h) of this kind;
  // false with the problem, naming the preset's file, in *error.
  bool ApplyPreset(const BaselinePreset& preset, std::string* error);
  // threads >= 1, and the kind's own options (their IsValid).
  bool IsValid(std::string* error) const;
};

// One sequence's sizes when they follow the footage (a baseline's `blob` >
// 0, components.h MovingBlobs).
struct SequenceSizes {
  std::string scene;        // "" for a directory or video
  MovingBlobs blobs;        // what was measured (height 0: too little moved)
  double ref_height = 0;    // the sizes' reference height used for it
  bool followed = false;    // ref_height came from the blobs (else measured for flow's hint only)
  int rows = 0;             // the sequence's frame height (0: no pair measured)
  bool dense = false;       // flow: dense traffic (flow.h dense_blobs), gated by the frame difference
};

// One sequence's camera, as RunBaseline found it.
struct SequenceMotion {
  std::string scene;                // "" for a directory or video
  CameraMotionDecision decision;    // measured under `auto` (else pairs == 0)
  bool compensated = false;
};

struct BaselineRun {
  std::vector<std::string> keys;
  std::vector<std::vector<Detection>> boxes;  // parallel to keys
  double seconds = 0;
  // bgsub: frames among keys whose boxes the warm-up dropped (the first
  // `warmup` frames fed to each sequence's model); 0 for the others.
  size_t warmup = 0;
  // One per sequence when the sizes follow the footage (and for flow, whose
  // hint compares its boxes with the blobs); empty otherwise.
  std::vector<SequenceSizes> sizes;
  // One per sequence for the kinds that compare frames; empty for the others.
  std::vector<SequenceMotion> motion;
};

// The camera motion of a run in one line under `auto` ("" otherwise): for
// one sequence its measurement and whether it was compensated; for several,
// which were compensated.
std::string DescribeMotion(const std::vector<SequenceMotion>& motion, CameraMotionMode mode);

// Whether the kind compares frames and so has a camera motion to follow.
bool ComparesFrames(BaselineKind kind);

// flow's dense-traffic sequences in one line ("" when there are none).
std::string DescribeDense(const std::vector<SequenceSizes>& sizes);

// The sizes of a run in one line ("" when they did not follow the footage):
// the measured blob heights and the reference heights they gave, as one
// value or a range over the sequences, and how many sequences moved too
// little and kept ref_height.
std::string DescribeSizes(const std::vector<SequenceSizes>& sizes);

// Runs the baseline over every pair (every kind but srp-phat, which is an
// std::invalid_argument here: RunBaselineJob runs it on a dataset's audio);
// `progress(done, total)` is called from
// time to time (may be empty). Throws InputError for bad frames (missing,
// unreadable, of another size than the frame before) and bad side inputs.
// `warn` receives one-line warnings (may be empty); for flow, a hint when
// its boxes are far larger than the footage's moving blobs (neighbours
// fused: dense traffic at a low frame rate).
BaselineRun RunBaseline(const FramePlan& plan, const BaselineOptions& options,
                        const std::function<void(size_t, size_t)>& progress = {},
                        const std::function<void(const std::string&)>& warn = {});

// Every baseline's parameters with their defaults, ranges and meaning: as
// text for --help (`markdown` false) or as the Markdown tables of
// docs/baselines.md, one "### NAME" section per baseline with parameters.
std::string BaselineParameterReference(bool markdown);

// False for the baselines that look at one frame only (detector, heatmap)
// or none (srp-phat): their plans include each sequence's first frame.
bool NeedsPreviousFrame(BaselineKind kind);

// The run as COCO results (io/coco_writer.h), every box of class 1, image
// by image in the plan's order; ResultsJson is their JSON text.
std::vector<CocoResult> CocoResults(const BaselineRun& run);
std::string ResultsJson(const BaselineRun& run);

}  // namespace avdet::baselines
