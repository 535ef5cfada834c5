#include "avdet/baselines/baseline.h"

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <chrono>
#include <filesystem>
#include <map>
#include <mutex>
#include <thread>

#include "avdet/core/parallel.h"
#include "avdet/core/enum_names.h"
#include "avdet/core/error.h"
#include "avdet/io/image_keys.h"

namespace avdet::baselines {

namespace {

constexpr EnumName<BaselineKind> kBaselineNames[] = {{BaselineKind::kFrameDiff, "framediff"},
                                                     {BaselineKind::kFlow, "flow"},
                                                     {BaselineKind::kDetector, "detector"},
                                                     {BaselineKind::kDetectorFlow, "detector+flow"},
                                                     {BaselineKind::kHeatmap, "heatmap"},
                                                     {BaselineKind::kBgSub, "bgsub"},
                                                     {BaselineKind::kSrpPhat, "srp-phat"}};

}  // namespace

std::string_view BaselineName(BaselineKind kind) { return NameOf(kBaselineNames, kind); }

std::optional<BaselineKind> BaselineFromName(std::string_view name) { return ValueOf(kBaselineNames, name); }

std::vector<std::string_view> BaselineNames() { return NamesOf(kBaselineNames); }

namespace {

constexpr Parameter<BaselineOptions> kDetectorFlowParameters[] = {
    {{"min_flow", ParameterType::kReal, 0, 1e4, false, "ref. pixels per pair",
      "mean flow magnitude inside a detector box needed to keep it (drops parked vehicles)"},
     &BaselineOptions::min_flow},
};

template <class Options>
void Append(std::vector<BoundParameter>* out, std::span<const Parameter<Options>> table, Options& options) {
  const std::vector<BoundParameter> bound = Bind(table, options);
  out->insert(out->end(), bound.begin(), bound.end());
}

}  // namespace

std::vector<BoundParameter> BaselineOptions::Parameters() {
  std::vector<BoundParameter> out;
  switch (kind) {
    case BaselineKind::kFrameDiff: Append(&out, FrameDiffOptions::ParameterTable(), framediff); break;
    case BaselineKind::kFlow: Append(&out, FlowOptions::ParameterTable(), flow); break;
    case BaselineKind::kDetector: Append(&out, DetectorOptions::ParameterTable(), detector); break;
    case BaselineKind::kDetectorFlow:
      Append(&out, DetectorOptions::ParameterTable(), detector);
      Append(&out, FlowOptions::ParameterTable(), flow);
      Append(&out, std::span<const Parameter<BaselineOptions>>(kDetectorFlowParameters), *this);
      break;
    case BaselineKind::kHeatmap: Append(&out, HeatmapOptions::ParameterTable(), heatmap); break;
    case BaselineKind::kBgSub: Append(&out, BgSubOptions::ParameterTable(), bgsub); break;
    case BaselineKind::kSrpPhat: Append(&out, SrpPhatOptions::ParameterTable(), srp_phat); break;
  }
  return out;
}

std::vector<BoundParameter> BaselineOptions::Parameters() const {
  return const_cast<BaselineOptions*>(this)->Parameters();
}

bool BaselineOptions::Set(const std::string& name, double value, std::string* error) {
  const std::vector<BoundParameter> parameters = Parameters();
  const BoundParameter* p = FindParameter(parameters, name);
  if (p == nullptr) {
    return Invalid(error, std::string(BaselineName(kind)) + " has no parameter \"" + name + "\"; its parameters are " +
                              ParameterNames(parameters));
  }
  if (std::string problem = AssignParameter(*p, value); !problem.empty()) {
    return Invalid(error, std::string(BaselineName(kind)) + " " + problem);
  }
  return true;
}

bool BaselineOptions::ApplyPreset(const BaselinePreset& preset, std::string* error) {
  if (preset.baseline != BaselineName(kind)) {
    return Invalid(error, preset.path + ": baseline: the preset is for " + preset.baseline + ", not " +
                              std::string(BaselineName(kind)));
  }
  for (const auto& [name, value] : preset.parameters) {
    std::string problem;
    if (!Set(name, value, &problem)) return Invalid(error, preset.path + ": parameters." + name + ": " + problem);
  }
  if (std::string problem; !IsValid(&problem)) return Invalid(error, preset.path + ": " + problem);
  return true;
}

std::string BaselineParameterReference(bool markdown) {
  std::string out;
  for (const std::string_view name : BaselineNames()) {
    BaselineOptions defaults;
    defaults.kind = *BaselineFromName(name);
    const std::vector<BoundParameter> parameters = defaults.Parameters();
    if (parameters.empty()) continue;
    if (markdown) {
      out += (out.empty() ? "### `" : "\n### `") + std::string(name) + "`\n\n" + ParameterTableMarkdown(parameters);
    } else {
      out += "--set parameters of " + std::string(name) + ":\n" + ParameterHelp(parameters);
    }
  }
  return out;
}

bool BaselineOptions::IsValid(std::string* error) const {
  if (threads < 1) return Invalid(error, "threads must be >= 1");
  switch (kind) {
    case BaselineKind::kFrameDiff: return framediff.IsValid(error);
    case BaselineKind::kFlow: return flow.IsValid(error);
    case BaselineKind::kDetector: return detector.IsValid(error);
    case BaselineKind::kDetectorFlow:
      if (!detector.IsValid(error) || !flow.IsValid(error)) return false;
      for (const BoundParameter& p : Bind(std::span<const Parameter<BaselineOptions>>(kDetectorFlowParameters), *this)) {
        if (std::string problem = CheckParameter(p); !problem.empty()) return Invalid(error, "detector+flow " + problem);
      }
      return true;
    case BaselineKind::kHeatmap: return heatmap.IsValid(error);
    case BaselineKind::kBgSub: return bgsub.IsValid(error);
    case BaselineKind::kSrpPhat: return srp_phat.IsValid(error);
  }
  return true;
}

namespace {

// Decodes frames, reusing the last one when the next pair starts with it.
class FrameCache {
 public:
  explicit FrameCache(const std::string& video) : video_(video) {}
  cv::Mat Get(const std::string& ref) {
    if (ref == last_ref_) return last_;
    cv::Mat img;
    if (video_.empty()) {
      img = ReadFrame(ref);
    } else {
      const long long number = std::stoll(ref.substr(1));
      if (!capture_.isOpened() || number < next_number_) {
        capture_ = OpenVideo(video_);
        next_number_ = 0;
      }
      while (next_number_ <= number) {
        if (!capture_.read(img)) throw InputError(video_, "frame " + std::to_string(number), "cannot decode the frame");
        ++next_number_;
      }
    }
    last_ref_ = ref;
    last_ = img;
    return img;
  }

 private:
  std::string video_;
  cv::VideoCapture capture_;
  long long next_number_ = 0;
  std::string last_ref_;
  cv::Mat last_;
};

// The frame differencing inputs of the last frame, reused as the next
// pair's previous frame.
struct Prepared {
  std::string ref;
  FrameDiffFrame image;
  FrameDiffFrame Get(const std::string& r, const cv::Mat& frame, const FrameDiffOptions& o) {
    if (r != ref) {
      image = FrameDiffPrepare(frame, o);
      ref = r;
    }
    return image;
  }
};

// The pair's flow: computed, or read from <flo_dir>/<key>.flo, which must
// match the frame's size.

// Under camera compensation the previous frame is first warped onto the
// current one by the tracked corners' homography (camera_motion.h), so
// that the flow is computed on what the camera's motion leaves; what the
// warped frame does not cover has no flow.
cv::Mat PairFlow(const BaselineOptions& o, const FramePair& pair, const cv::Mat& previous, const cv::Mat& current) {
  if (o.flow.backend != FlowBackend::kFloFiles) {
    if (o.flow.compensate_camera) {
      if (const FrameMotion motion = EstimateFrameMotion(GrayFrame(previous), GrayFrame(current)); motion.moving) {
        cv::Mat warped, covered;
        WarpOntoCurrent(previous, motion, 8, &warped, &covered);
        cv::Mat flow = ComputeFlow(warped, current, o.flow);
        flow.setTo(cv::Scalar(0, 0), covered == 0);
        return flow;
      }
    }
    return ComputeFlow(previous, current, o.flow);
  }
  const std::string path = PathInside(o.flow.flo_dir, pair.key, ".flo");
  const cv::Mat flow = ReadFloMat(path);
  if (flow.size() != current.size()) {
    throw InputError(path, "", "flow of " + std::to_string(flow.cols) + " x " + std::to_string(flow.rows) +
                                   " for a frame of " + std::to_string(current.cols) + " x " + std::to_string(current.rows));
  }
  return flow;
}

std::vector<Detection> RunPair(const BaselineOptions& o, const FramePair& pair, const cv::Mat& previous,
                               const cv::Mat& current, Detector* detector, Prepared* prepared) {
  switch (o.kind) {
    case BaselineKind::kFrameDiff: {
      const FrameDiffFrame a = prepared->Get(pair.previous_ref, previous, o.framediff);
      return FrameDiffBoxesPrepared(a, prepared->Get(pair.current_ref, current, o.framediff), o.framediff);
    }
    case BaselineKind::kFlow: {
      const cv::Mat magnitude = FlowMagnitude(PairFlow(o, pair, previous, current), o.flow);
      return FlowBoxes(GateByDifference(magnitude, previous, current, o.flow), o.flow);
    }
    case BaselineKind::kDetector: return detector->Detect(current, pair.key);
    case BaselineKind::kDetectorFlow: {
      const cv::Mat magnitude = FlowMagnitude(PairFlow(o, pair, previous, current), o.flow);
      const double min_flow_units = FrameUnits::ForFrame(magnitude.rows, o.flow.ref_height, 1).frame;
      std::vector<Detection> kept;
      for (const Detection& d : detector->Detect(current, pair.key)) {
        const cv::Rect r = cv::Rect(static_cast<int>(std::floor(d.box.x)), static_cast<int>(std::floor(d.box.y)),
                                    std::max(1, static_cast<int>(std::ceil(d.box.w))),
                                    std::max(1, static_cast<int>(std::ceil(d.box.h)))) &
                           cv::Rect(0, 0, magnitude.cols, magnitude.rows);
        if (r.area() == 0) continue;
        if (cv::mean(magnitude(r))[0] >= o.min_flow * min_flow_units) kept.push_back(d);
      }
      return kept;
    }
    case BaselineKind::kHeatmap:
      return HeatmapBoxes(ReadHeatmap(FindHeatmap(o.heatmap.dir, pair.key)), current.size(), o.heatmap);
    case BaselineKind::kBgSub: break;  // sequential: RunBackgroundSubtraction
    case BaselineKind::kSrpPhat: break;  // audio: pipelines/baseline.h
  }
  return {};
}

// bgsub: the pairs in order, one model per sequence (a scene of the
// dataset layout, or the whole directory or video), every frame of the
// sequence fed in order: the pair's previous frame first when the model has
// not seen it (the start of a sequence, or a gap between test images),
// with the frames between them from the sequence's full listing.
void RunBackgroundSubtraction(const FramePlan& plan, const std::function<const BaselineOptions&(const std::string&)>& options_for,
                              BaselineRun* run, const std::function<void(size_t, size_t)>& progress) {
  FrameCache cache(plan.video);
  std::unique_ptr<BackgroundSubtraction> model;
  std::string scene, last_fed, first_ref;
  cv::Size size;  // the sequence's frame size
  // Feeds one frame to the model, naming the frame when OpenCV refuses it
  // (a frame of another size than the sequence's).
  auto feed = [&](const std::string& ref, bool boxed, std::vector<Detection>* boxes) {
    const cv::Mat frame = cache.Get(ref);
    if (first_ref.empty()) {
      first_ref = ref;
      size = frame.size();
    } else if (frame.size() != size) {
      // OpenCV's models would silently start afresh.
      throw InputError(ref, "", "is " + std::to_string(frame.cols) + " x " + std::to_string(frame.rows) +
                                    " but the sequence's frames (" + first_ref + ") are " + std::to_string(size.width) +
                                    " x " + std::to_string(size.height));
    }
    try {
      if (boxed) {
        *boxes = model->Apply(frame);
      } else {
        model->Learn(frame);
      }
    } catch (const cv::Exception& e) {
      throw InputError(ref, "", "OpenCV cannot process this frame: " + e.err);
    }
    last_fed = ref;
  };
  const size_t n = plan.pairs.size();
  for (size_t i = 0; i < n; ++i) {
    const FramePair& pair = plan.pairs[i];
    const BaselineOptions& o = options_for(pair.scene);
    if (!model || pair.scene != scene) {
      model = std::make_unique<BackgroundSubtraction>(o.bgsub);
      scene = pair.scene;
      last_fed.clear();
      first_ref.clear();
    }
    for (const std::string& ref : pair.between_refs) {
      if (ref != last_fed) feed(ref, false, nullptr);
    }
    if (pair.between_refs.empty() && !pair.previous_ref.empty() && pair.previous_ref != last_fed) {
      feed(pair.previous_ref, false, nullptr);
    }
    run->keys[i] = pair.key;
    feed(pair.current_ref, true, &run->boxes[i]);
    if (model->FramesSeen() <= o.bgsub.warmup) ++run->warmup;
    if (progress && ((i + 1) % 8 == 0 || i + 1 == n)) progress(i + 1, n);
  }
}

}  // namespace

namespace {
constexpr int kMinFlowFrameSide = 12;

// The kind's footage-size fields, or nullptrs for the kinds without sizes
// (detector, heatmap, srp-phat).
std::pair<double*, double*> SizeFields(BaselineOptions& o) {
  switch (o.kind) {
    case BaselineKind::kFrameDiff: return {&o.framediff.blob, &o.framediff.ref_height};
    case BaselineKind::kFlow:
    case BaselineKind::kDetectorFlow: return {&o.flow.blob, &o.flow.ref_height};
    case BaselineKind::kBgSub: return {&o.bgsub.blob, &o.bgsub.ref_height};
    case BaselineKind::kDetector:
    case BaselineKind::kHeatmap:
    case BaselineKind::kSrpPhat: break;
  }
  return {nullptr, nullptr};
}


void SetCompensation(BaselineOptions* o, bool on) {
  o->framediff.compensate_camera = on;
  o->flow.compensate_camera = on;
  o->bgsub.compensate_camera = on;
}

// Options per sequence (the plan's scenes, in order of first appearance):
// the camera motion of each (its mode, or under `auto` what the sampled
// pairs show: CameraMotionMeter), and the sizes of the footage
// (components.h MovingBlobs) when the kind's blob > 0. Both are measured on
// the same sampled pairs, read once. Pairs whose frames differ in size are
// left out of the measurement (the run itself names them).
std::vector<BaselineOptions> SequenceOptions(const FramePlan& plan, const BaselineOptions& options, bool flow_hint,
                                             std::map<std::string, size_t>* sequence_of,
                                             std::vector<SequenceSizes>* sizes, std::vector<SequenceMotion>* motion) {
  std::vector<std::vector<size_t>> members;
  for (size_t i = 0; i < plan.pairs.size(); ++i) {
    const auto [it, added] = sequence_of->emplace(plan.pairs[i].scene, members.size());
    if (added) members.emplace_back();
    members[it->second].push_back(i);
  }
  std::vector<BaselineOptions> out(members.size(), options);
  const bool compares = ComparesFrames(options.kind);
  const bool measure_motion = compares && options.camera_motion == CameraMotionMode::kAuto;
  if (compares) {
    motion->resize(members.size());
    for (const auto& [scene, index] : *sequence_of) (*motion)[index].scene = scene;
  }
  BaselineOptions probe = options;
  const auto [blob, ref_height] = SizeFields(probe);
  // flow measures for its hint (FlowFusionHint, when there is `warn` to
  // give it to) even when its sizes do not follow. Where the camera is
  // compensated, the frames' raw differences measure the camera's motion,
  // not the vehicles': the blobs are measured once it is taken out.
  const bool flow_dense = options.kind == BaselineKind::kFlow && options.flow.dense_blobs > 0;
  const bool wants_sizes = blob != nullptr && (*blob > 0 || flow_dense || (flow_hint && options.kind == BaselineKind::kFlow));
  std::vector<SequenceSizes> measured(members.size());
  for (const auto& [scene, index] : *sequence_of) measured[index].scene = scene;
  FrameCache cache(plan.video);
  bool any_sizes = false;
  for (size_t s = 0; s < members.size(); ++s) {
    // One read of each sampled pair feeds both measurements.
    CameraMotionMeter motion_meter;
    MovingBlobMeter meter;
    int rows = 0;
    const bool fixed = compares && options.camera_motion == CameraMotionMode::kOn;
    if (measure_motion || (wants_sizes && !fixed)) {
      const std::vector<size_t> sampled = BlobSampleIndices(members[s].size());
      for (size_t j = 0; j < sampled.size(); ++j) {
        // The motion from every other sampled pair: 12 of the 24.
        const bool for_motion = measure_motion && j % 2 == 0;
        if (!for_motion && !wants_sizes) continue;
        const FramePair& pair = plan.pairs[members[s][sampled[j]]];
        if (pair.previous_ref.empty()) continue;
        const cv::Mat previous = cache.Get(pair.previous_ref);
        const cv::Mat current = cache.Get(pair.current_ref);
        if (previous.size() != current.size() || current.empty()) continue;
        if (for_motion) motion_meter.Add(previous, current);
        if (wants_sizes) {
          rows = current.rows;
          meter.Add(previous, current);
        }
      }
    }
    bool compensated = false;
    if (compares) {
      SequenceMotion& m = (*motion)[s];
      if (measure_motion) m.decision = motion_meter.Result();
      compensated = m.compensated = fixed || (measure_motion && m.decision.moving);
      SetCompensation(&out[s], compensated);
    }
    if (!wants_sizes) continue;
    if (compensated) {
      // The blobs of the frames with the camera's motion taken out (the
      // previous frame warped onto the current one; what neither frame
      // covers does not differ), as the compensated baseline sees them.
      meter = MovingBlobMeter();
      rows = 0;
      for (const size_t k : BlobSampleIndices(members[s].size())) {
        const FramePair& pair = plan.pairs[members[s][k]];
        if (pair.previous_ref.empty()) continue;
        const cv::Mat previous = cache.Get(pair.previous_ref);
        const cv::Mat current = cache.Get(pair.current_ref);
        if (previous.size() != current.size() || current.empty()) continue;
        rows = current.rows;
        cv::Mat previous_gray = GrayFrame(previous), current_gray = GrayFrame(current);
        if (const FrameMotion fm = EstimateFrameMotion(previous_gray, current_gray); fm.moving) {
          cv::Mat warped, covered;
          WarpOntoCurrent(previous_gray, fm, 2, &warped, &covered);
          current_gray.copyTo(warped, covered == 0);
          previous_gray = warped;
        }
        meter.Add(previous_gray, current_gray);
      }
    }
    SequenceSizes& record = measured[s];
    record.blobs = meter.Result();
    const auto [b, r] = SizeFields(out[s]);
    const bool follow = *b > 0;
    const double followed_height = FootageRefHeight(rows, record.blobs, *b, *r);
    record.ref_height = followed_height;
    if (follow) *r = followed_height;
    record.followed = follow && record.blobs.height > 0;
    record.rows = rows;
    if (flow_dense && record.blobs.pairs > 0 &&
        static_cast<double>(record.blobs.blobs) >= options.flow.dense_blobs * static_cast<double>(record.blobs.pairs)) {
      record.dense = true;
      FlowOptions& f = out[s].flow;
      f.gate_by_difference = true;
      f.close = f.dense_close;
      f.box_scale = f.dense_box_scale;
    }
    any_sizes = true;
  }
  if (any_sizes) *sizes = std::move(measured);
  return out;
}

// flow's boxes against the footage's moving blobs: a one-line hint when,
// in some sequence, the median box side (square root of its area) is
// kFlowFusionRatio times the blob height or more and the footage is dense
// (kDenseBlobsPerPair moving blobs per measured pair); when it is half the
// frame height or more, the frame moves as a whole (a moving camera), which
// the hint says instead.
constexpr double kFlowFusionRatio = 2.2;
constexpr double kDenseBlobsPerPair = 60;
std::string FlowFusionHint(const FramePlan& plan, const BaselineRun& run, const std::map<std::string, size_t>& sequence_of) {
  if (run.sizes.size() != sequence_of.size()) return "";  // nothing measured (every sequence compensated)
  std::vector<std::vector<double>> sides(run.sizes.size());
  for (size_t i = 0; i < run.keys.size(); ++i) {
    const auto it = sequence_of.find(plan.pairs[i].scene);
    if (it == sequence_of.end()) continue;
    for (const Detection& d : run.boxes[i]) sides[it->second].push_back(std::sqrt(d.box.w * d.box.h));
  }
  double worst = 0;
  size_t at = 0;
  double side_at = 0;
  bool camera_at = false;
  for (size_t s = 0; s < sides.size(); ++s) {
    const MovingBlobs& b = run.sizes[s].blobs;
    if (sides[s].size() < 8 || b.height <= 0) continue;
    std::nth_element(sides[s].begin(), sides[s].begin() + static_cast<std::ptrdiff_t>(sides[s].size() / 2), sides[s].end());
    const double side = sides[s][sides[s].size() / 2];
    const bool whole_frame = side >= 0.5 * run.sizes[s].rows;
    // Dense: many moving blobs in a pair (NGSIM US-101: 120-170; CDnet
    // highway 27, the synthetic static scenes 7-25), unless the frame moves
    // as a whole (the camera), whatever the count.
    if (!whole_frame && static_cast<double>(b.blobs) < kDenseBlobsPerPair * static_cast<double>(b.pairs)) continue;
    if (side / b.height > worst) {
      worst = side / b.height;
      at = s;
      side_at = side;
      camera_at = whole_frame;
    }
  }
  if (worst < kFlowFusionRatio) return "";
  char text[512];
  if (camera_at) {
    std::snprintf(text, sizeof text,
                  "flow: its median box side is %.0f px of %d rows%s%s: the whole frame moves, as from a moving camera; "
                  "--camera-motion subtracts it",
                  side_at, run.sizes[at].rows, run.sizes[at].scene.empty() ? "" : ", ", run.sizes[at].scene.c_str());
    return text;
  }
  std::snprintf(text, sizeof text,
                "flow: its boxes are %.1f times the footage's typical moving blob (median side %.0f px against %.0f px%s%s): "
                "neighbouring vehicles fuse in the flow field, as in dense traffic at a low frame rate where vehicles move "
                "about half their length between frames; framediff or bgsub keep them apart (docs/baselines.md, \"Dense "
                "traffic\")",
                worst, side_at, run.sizes[at].blobs.height, run.sizes[at].scene.empty() ? "" : ", ",
                run.sizes[at].scene.c_str());
  return text;
}

}  // namespace

bool ComparesFrames(BaselineKind kind) {
  return kind == BaselineKind::kFrameDiff || kind == BaselineKind::kFlow || kind == BaselineKind::kDetectorFlow ||
         kind == BaselineKind::kBgSub;
}

std::string DescribeMotion(const std::vector<SequenceMotion>& motion, CameraMotionMode mode) {
  if (motion.empty() || mode != CameraMotionMode::kAuto) return "";
  if (motion.size() == 1) {
    return "camera motion: " + motion.front().decision.Describe() +
           (motion.front().compensated ? "; compensated (--camera-motion off keeps the frames as they are)"
                                       : "; frames kept as they are");
  }
  std::vector<std::string> moved;
  for (const SequenceMotion& m : motion) {
    if (m.compensated) moved.push_back(m.scene);
  }
  if (moved.empty()) return "camera motion: still in every one of " + std::to_string(motion.size()) + " sequences";
  std::string line = "camera motion: compensated in " + std::to_string(moved.size()) + " of " +
                     std::to_string(motion.size()) + " sequences (";
  for (size_t i = 0; i < moved.size() && i < 4; ++i) line += (i ? ", " : "") + moved[i];
  if (moved.size() > 4) line += ", ...";
  return line + "; --camera-motion off keeps the frames as they are)";
}

bool NeedsPreviousFrame(BaselineKind kind) {
  return kind != BaselineKind::kDetector && kind != BaselineKind::kHeatmap && kind != BaselineKind::kSrpPhat;
}

BaselineRun RunBaseline(const FramePlan& plan, const BaselineOptions& options,
                        const std::function<void(size_t, size_t)>& progress,
                        const std::function<void(const std::string&)>& warn) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  if (options.kind == BaselineKind::kSrpPhat) {
    throw std::invalid_argument("srp-phat reads a dataset's audio, not frames: run it through RunBaselineJob");
  }
  const auto start = std::chrono::steady_clock::now();
  const size_t n = plan.pairs.size();
  BaselineRun run;
  run.keys.resize(n);
  run.boxes.resize(n);
  const bool needs_previous = NeedsPreviousFrame(options.kind);
  // Exported detections are read once, against the frames of the run.
  std::shared_ptr<const ExportedDetections> exported;
  if ((options.kind == BaselineKind::kDetector || options.kind == BaselineKind::kDetectorFlow) &&
      !options.detector.detections.empty()) {
    std::vector<std::string> keys;
    keys.reserve(n);
    for (const FramePair& pair : plan.pairs) keys.push_back(pair.key);
    exported = ReadExportedDetections(options.detector, keys, warn);
  }
  std::map<std::string, size_t> sequence_of;
  const std::vector<BaselineOptions> per_sequence =
      SequenceOptions(plan, options, static_cast<bool>(warn), &sequence_of, &run.sizes, &run.motion);
  auto options_for = [&](const std::string& scene) -> const BaselineOptions& { return per_sequence[sequence_of.at(scene)]; };
  if (options.kind == BaselineKind::kBgSub) {
    RunBackgroundSubtraction(plan, options_for, &run, progress);
    run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return run;
  }
  const size_t threads = plan.video.empty() ? std::min<size_t>(static_cast<size_t>(options.threads), std::max<size_t>(1, n)) : 1;
  std::atomic<size_t> done{0};
  std::mutex failure_mutex, progress_mutex;
  std::exception_ptr failure;
  auto work = [&](size_t first, size_t last) {
    try {
      FrameCache cache(plan.video);
      Prepared prepared;
      std::unique_ptr<Detector> detector;
      if (options.kind == BaselineKind::kDetector || options.kind == BaselineKind::kDetectorFlow) {
        detector = std::make_unique<Detector>(options.detector, exported);
      }
      for (size_t i = first; i < last; ++i) {
        const FramePair& pair = plan.pairs[i];
        cv::Mat previous;
        if (needs_previous) previous = cache.Get(pair.previous_ref);
        const cv::Mat current = cache.Get(pair.current_ref);
        if (needs_previous && previous.size() != current.size()) {
          throw InputError(pair.current_ref, "", "is " + std::to_string(current.cols) + " x " + std::to_string(current.rows) +
                                                     " but the frame before it (" + pair.previous_ref + ") is " +
                                                     std::to_string(previous.cols) + " x " + std::to_string(previous.rows));
        }
        run.keys[i] = pair.key;
        if (options.kind == BaselineKind::kFlow || options.kind == BaselineKind::kDetectorFlow) {
          // DIS needs 12 pixels; every backend gets frames it can work on.
          if (current.cols < kMinFlowFrameSide || current.rows < kMinFlowFrameSide) {
            throw InputError(pair.current_ref, "", "is " + std::to_string(current.cols) + " x " +
                                                       std::to_string(current.rows) + " pixels; the flow baselines need " +
                                                       std::to_string(kMinFlowFrameSide) + " x " +
                                                       std::to_string(kMinFlowFrameSide) + " or more");
          }
        }
        try {
          run.boxes[i] = RunPair(options_for(pair.scene), pair, previous, current, detector.get(), &prepared);
        } catch (const cv::Exception& e) {
          // One line naming the frame, not OpenCV's assertion text.
          throw InputError(pair.current_ref, "", "OpenCV cannot process this frame: " + e.err);
        }
        const size_t d = ++done;
        if (progress && (d % 8 == 0 || d == n)) {
          std::lock_guard<std::mutex> lock(progress_mutex);
          progress(d, n);
        }
        std::lock_guard<std::mutex> lock(failure_mutex);
        if (failure) return;
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(failure_mutex);
      if (!failure) failure = std::current_exception();
    }
  };
  // Each thread a contiguous run of pairs (its previous frame carried along).
  ParallelFor(threads, static_cast<int>(threads), [&](size_t t) { work(n * t / threads, n * (t + 1) / threads); });
  if (failure) std::rethrow_exception(failure);
  // A compensated sequence was not measured (SequenceOptions): no hint for it.
  if (options.kind == BaselineKind::kFlow && warn) {
    if (const std::string hint = FlowFusionHint(plan, run, sequence_of); !hint.empty()) warn(hint);
  }
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return run;
}

std::string DescribeDense(const std::vector<SequenceSizes>& sizes) {
  size_t dense = 0;
  const SequenceSizes* first = nullptr;
  for (const SequenceSizes& s : sizes) {
    if (!s.dense) continue;
    if (dense++ == 0) first = &s;
  }
  if (dense == 0) return "";
  char text[240];
  const double per_pair = static_cast<double>(first->blobs.blobs) / static_cast<double>(std::max<size_t>(1, first->blobs.pairs));
  std::snprintf(text, sizeof text,
                "dense traffic (%.0f moving blobs a pair%s%s): flow counted only where the frames differ, so that "
                "neighbours stay apart (%zu of %zu sequences; --set dense_blobs=0 turns it off)",
                per_pair, first->scene.empty() ? "" : " in ", first->scene.c_str(), dense, sizes.size());
  return text;
}

std::string DescribeSizes(const std::vector<SequenceSizes>& sizes) {
  if (std::none_of(sizes.begin(), sizes.end(), [](const SequenceSizes& s) { return s.followed; })) return "";
  double h0 = 0, h1 = 0, r0 = 0, r1 = 0, kept = 0;
  size_t measured = 0, still = 0;
  for (const SequenceSizes& s : sizes) {
    if (s.blobs.height <= 0) {
      ++still;
      kept = s.ref_height;
      continue;
    }
    h0 = measured == 0 ? s.blobs.height : std::min(h0, s.blobs.height);
    h1 = std::max(h1, s.blobs.height);
    r0 = measured == 0 ? s.ref_height : std::min(r0, s.ref_height);
    r1 = std::max(r1, s.ref_height);
    ++measured;
  }
  auto range = [](double a, double b, int digits) {
    char text[64];
    if (std::lround(a) == std::lround(b)) std::snprintf(text, sizeof text, "%.*f", digits, a);
    else std::snprintf(text, sizeof text, "%.*f-%.*f", digits, a, digits, b);
    return std::string(text);
  };
  std::string out = "sizes from the footage";
  if (sizes.size() > 1) out += " of " + std::to_string(sizes.size()) + " sequences";
  if (measured > 0) {
    out += ": moving blobs " + range(h0, h1, 0) + " px high";
    if (sizes.size() == 1) {
      out += " (" + std::to_string(sizes[0].blobs.blobs) + " in " + std::to_string(sizes[0].blobs.pairs) + " pairs)";
    }
    out += ", reference height " + range(r0, r1, 0);
  }
  if (still > 0) {
    out += std::string(measured > 0 ? "; " : ": ") + std::to_string(still) +
           (still == 1 ? " sequence moved" : " sequences moved") + " too little to measure and kept ref_height " +
           range(kept, kept, 0);
  }
  return out;
}

std::vector<CocoResult> CocoResults(const BaselineRun& run) {
  std::vector<CocoResult> out;
  for (size_t i = 0; i < run.keys.size(); ++i) {
    for (const Detection& d : run.boxes[i]) out.push_back({run.keys[i], 1, d.box, d.score});
  }
  return out;
}

std::string ResultsJson(const BaselineRun& run) { return CocoResultsJson(CocoResults(run)); }

}  // namespace avdet::baselines
