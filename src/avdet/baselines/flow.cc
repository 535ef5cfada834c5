#include "avdet/baselines/flow.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/optflow.hpp>
#include <opencv2/video/tracking.hpp>

#include <cmath>
#include <filesystem>

#include "avdet/baselines/camera_motion.h"
#include "avdet/baselines/components.h"
#include "avdet/core/enum_names.h"
#include "avdet/core/error.h"
#include "avdet/io/flo_file.h"
#include "avdet/io/input_file.h"

namespace avdet::baselines {

namespace {

constexpr EnumName<FlowBackend> kFlowBackendNames[] = {
    {FlowBackend::kDisUltrafast, "dis-ultrafast"}, {FlowBackend::kDisFast, "dis-fast"},
    {FlowBackend::kDisMedium, "dis-medium"},       {FlowBackend::kFarneback, "farneback"},
    {FlowBackend::kTvl1, "tvl1"},                  {FlowBackend::kFloFiles, "flo"}};

}  // namespace

std::string_view FlowBackendName(FlowBackend backend) { return NameOf(kFlowBackendNames, backend); }

std::optional<FlowBackend> FlowBackendFromName(std::string_view name) { return ValueOf(kFlowBackendNames, name); }

namespace {

using FlowParameter = Parameter<FlowOptions>;
using T = ParameterType;
constexpr FlowParameter kFlowParameters[] = {
    {{"magnitude", T::kReal, 0, 1e4, false, "ref. pixels per pair", "flow magnitude a pixel needs to count as moving"},
     &FlowOptions::magnitude},
    {{"close", T::kInteger, 0, kMaxKernelPixels, false, "ref. pixels", "closing kernel, joins a vehicle's parts"},
     &FlowOptions::close},
    {{"min_area", T::kInteger, 1, 1e9, false, "ref. pixels", "smallest component kept"}, &FlowOptions::min_area},
    {{"mass", T::kBoolean, 0, 1, false, "", "score by summed (1) or mean (0) magnitude"}, &FlowOptions::mass},
    {{"box_scale", T::kReal, 0, 1, true, "", "scale, a share of ref_height, of the magnitude image that is thresholded and labelled"},
     &FlowOptions::box_scale},
    {{"ransac_threshold", T::kReal, 0, 1e4, true, "ref. pixels", "RANSAC reprojection threshold of the camera-motion homography"},
     &FlowOptions::ransac_threshold},
    {kRefHeightSpec, &FlowOptions::ref_height},
    {kBlobSpec, &FlowOptions::blob},
    {{"flow_scale", T::kReal, 0, 4, true, "",
      "the flow is computed at this share of ref_height (enlarged or reduced; none when ref_height is 0)"},
     &FlowOptions::flow_scale},
    {kSplitSpec, &FlowOptions::split},
    {{"dense_blobs", T::kReal, 0, 1e6, false, "blobs per pair",
      "a sequence with this many moving blobs per measured pair or more is dense traffic (0: never)"},
     &FlowOptions::dense_blobs},
    {{"difference", T::kReal, 0, 255, false, "grey levels",
      "dense traffic: flow counts only where the frames differ by more than this (3 x 3 blurred grey)"},
     &FlowOptions::difference},
    {{"dense_close", T::kInteger, 0, kMaxKernelPixels, false, "ref. pixels", "dense traffic: the closing kernel"},
     &FlowOptions::dense_close},
    {{"dense_box_scale", T::kReal, 0, 1, true, "", "dense traffic: box_scale"}, &FlowOptions::dense_box_scale},
};

}  // namespace

std::span<const Parameter<FlowOptions>> FlowOptions::ParameterTable() { return kFlowParameters; }

bool FlowOptions::IsValid(std::string* error) const {
  for (const BoundParameter& p : Bind(ParameterTable(), *this)) {
    if (std::string problem = CheckParameter(p); !problem.empty()) return Invalid(error, "flow " + problem);
  }
  if (backend == FlowBackend::kFloFiles && flo_dir.empty()) {
    return Invalid(error, "the flo backend needs a directory of .flo files (--flo-dir)");
  }
  return true;
}

namespace {
constexpr int kMinFlowWorkSide = 16;
}  // namespace

cv::Mat ComputeFlow(const cv::Mat& previous, const cv::Mat& current, const FlowOptions& options) {
  cv::Mat a, b, flow;
  cv::cvtColor(previous, a, cv::COLOR_BGR2GRAY);
  cv::cvtColor(current, b, cv::COLOR_BGR2GRAY);
  // The flow is computed at flow_scale * ref_height rows, so that a method
  // with fixed patch sizes and pyramid (DIS) sees the same detail at any
  // frame size; it is resized back and its vectors carried to frame pixels.
  double r = options.ref_height > 0 ? options.flow_scale * options.ref_height / a.rows : 1.0;
  // Enlarging is bounded: a long, low frame (a strip of a few rows) would
  // otherwise grow past any memory.
  const double pixels = static_cast<double>(a.rows) * a.cols;
  if (r > 1 && pixels * r * r > kMaxFlowWorkPixels) r = std::max(1.0, std::sqrt(kMaxFlowWorkPixels / pixels));
  // Reducing is bounded too: DIS needs 12 pixels, so the shorter side keeps
  // at least kMinFlowWorkSide (a tiny ref_height or blob asks for less).
  const int shorter = std::min(a.rows, a.cols);
  if (r < 1 && shorter * r < kMinFlowWorkSide) r = std::min(1.0, static_cast<double>(kMinFlowWorkSide) / shorter);
  const bool resized = std::abs(r - 1) > 1e-9;
  if (resized) {
    const cv::Size work = ScaledSize(a.size(), r);
    const int interpolation = r < 1 ? cv::INTER_AREA : cv::INTER_LINEAR;
    cv::resize(a, a, work, 0, 0, interpolation);
    cv::resize(b, b, work, 0, 0, interpolation);
  }
  switch (options.backend) {
    case FlowBackend::kDisUltrafast:
    case FlowBackend::kDisFast:
    case FlowBackend::kDisMedium: {
      const int preset = options.backend == FlowBackend::kDisUltrafast ? cv::DISOpticalFlow::PRESET_ULTRAFAST
                         : options.backend == FlowBackend::kDisFast    ? cv::DISOpticalFlow::PRESET_FAST
                                                                       : cv::DISOpticalFlow::PRESET_MEDIUM;
      // One instance per thread, preset and working size: OpenCV's DIS keeps
      // buffers of its last size, and after frames of another size its
      // flow differs (measured: NGSIM flow AP@0.1 0.0519 -> 0.0379 after a
      // run on smaller frames in the same thread).
      thread_local cv::Ptr<cv::DISOpticalFlow> dis[3];
      thread_local cv::Size dis_size[3];
      cv::Ptr<cv::DISOpticalFlow>& d = dis[preset];
      if (!d || dis_size[preset] != a.size()) {
        d = cv::DISOpticalFlow::create(preset);
        dis_size[preset] = a.size();
      }
      d->calc(a, b, flow);
      break;
    }
    case FlowBackend::kFarneback:
      cv::calcOpticalFlowFarneback(a, b, flow, 0.5, 4, 21, 3, 7, 1.5, 0);
      break;
    case FlowBackend::kTvl1: {
      thread_local cv::Ptr<cv::optflow::DualTVL1OpticalFlow> tvl1;
      thread_local cv::Size tvl1_size;
      if (!tvl1 || tvl1_size != a.size()) {  // as DIS above
        tvl1 = cv::optflow::DualTVL1OpticalFlow::create();
        tvl1_size = a.size();
      }
      tvl1->calc(a, b, flow);
      break;
    }
    case FlowBackend::kFloFiles:
      throw std::logic_error("flo files are read by key, not computed");
  }
  if (resized) {
    cv::Mat back;
    cv::resize(flow, back, previous.size(), 0, 0, cv::INTER_LINEAR);
    const double sx = static_cast<double>(previous.cols) / flow.cols, sy = static_cast<double>(previous.rows) / flow.rows;
    cv::Mat parts[2];
    cv::split(back, parts);
    parts[0] *= sx;
    parts[1] *= sy;
    cv::merge(parts, 2, back);
    return back;
  }
  return flow;
}

cv::Mat ReadFloMat(const std::string& path) {
  FlowField f = ReadFlo(path);
  return cv::Mat(f.height, f.width, CV_32FC2, f.uv.data()).clone();
}

void WriteFloMat(const std::string& path, const cv::Mat& flow) {
  CV_Assert(flow.type() == CV_32FC2 && flow.isContinuous());
  FlowField f;
  f.width = flow.cols;
  f.height = flow.rows;
  f.uv.assign(reinterpret_cast<const float*>(flow.data), reinterpret_cast<const float*>(flow.data) + flow.total() * 2);
  WriteFlo(path, f);
}

cv::Mat RemoveCameraMotion(const cv::Mat& flow, double ransac_threshold) {
  std::vector<cv::Point2f> from, to;
  const int step = 16;
  for (int y = step / 2; y < flow.rows; y += step) {
    for (int x = step / 2; x < flow.cols; x += step) {
      const cv::Vec2f f = flow.at<cv::Vec2f>(y, x);
      from.emplace_back(static_cast<float>(x), static_cast<float>(y));
      to.emplace_back(x + f[0], y + f[1]);
    }
  }
  if (from.size() < 8) return flow.clone();
  const cv::Mat h = cv::findHomography(from, to, cv::RANSAC, ransac_threshold, cv::noArray(), 2000, 0.995);
  if (h.empty()) return flow.clone();
  // Where the camera motion carries a pixel out of the next frame (or it
  // lies on the border), the flow has no valid correspondence: the residual
  // is set to zero there rather than counted as motion.
  constexpr double kMargin = 8;
  cv::Mat residual(flow.size(), CV_32FC2);
  const cv::Matx33d m(h);
  for (int y = 0; y < flow.rows; ++y) {
    const cv::Vec2f* f = flow.ptr<cv::Vec2f>(y);
    cv::Vec2f* r = residual.ptr<cv::Vec2f>(y);
    for (int x = 0; x < flow.cols; ++x) {
      const cv::Vec3d p = m * cv::Vec3d(x, y, 1);
      const double qx = p[0] / p[2], qy = p[1] / p[2];
      const bool valid = qx >= kMargin && qx < flow.cols - kMargin && qy >= kMargin && qy < flow.rows - kMargin &&
                         x >= kMargin && x < flow.cols - kMargin && y >= kMargin && y < flow.rows - kMargin;
      r[x] = valid ? cv::Vec2f(static_cast<float>(f[x][0] - (qx - x)), static_cast<float>(f[x][1] - (qy - y)))
                   : cv::Vec2f(0, 0);
    }
  }
  return residual;
}

cv::Mat FlowMagnitude(const cv::Mat& flow, const FlowOptions& options) {
  const double k = FrameUnits::ForFrame(flow.rows, options.ref_height, 1).frame;
  const cv::Mat f = options.compensate_camera ? RemoveCameraMotion(flow, options.ransac_threshold * k) : flow;
  cv::Mat parts[2], magnitude;
  cv::split(f, parts);
  cv::magnitude(parts[0], parts[1], magnitude);
  return magnitude;
}

cv::Mat GateByDifference(const cv::Mat& magnitude, const cv::Mat& previous, const cv::Mat& current,
                         const FlowOptions& options) {
  if (!options.gate_by_difference || options.difference <= 0) return magnitude;
  cv::Mat a, b, diff, mask;
  cv::cvtColor(previous, a, cv::COLOR_BGR2GRAY);
  cv::cvtColor(current, b, cv::COLOR_BGR2GRAY);
  cv::Mat covered;
  if (options.compensate_camera) {
    // The previous frame seen from the current view: the difference of
    // what moved against the background.
    if (const FrameMotion motion = EstimateFrameMotion(a, b); motion.moving) {
      cv::Mat warped;
      WarpOntoCurrent(a, motion, 0, &warped, &covered);
      a = warped;
    }
  }
  cv::GaussianBlur(a, a, cv::Size(3, 3), 0);
  cv::GaussianBlur(b, b, cv::Size(3, 3), 0);
  cv::absdiff(a, b, diff);
  cv::threshold(diff, mask, options.difference, 255, cv::THRESH_BINARY);
  if (!covered.empty()) mask.setTo(0, covered == 0);
  cv::Mat out = magnitude.clone();
  out.setTo(0, mask == 0);
  return out;
}

std::vector<Detection> FlowBoxes(const cv::Mat& magnitude, const FlowOptions& options) {
  const FrameUnits u = FrameUnits::ForFrame(magnitude.rows, options.ref_height, options.box_scale);
  cv::Mat small = magnitude;
  if (u.resize < 1) cv::resize(magnitude, small, ScaledSize(magnitude.size(), u.resize), 0, 0, cv::INTER_AREA);
  cv::Mat mask;
  // Magnitudes are in frame pixels: the threshold is carried to them.
  cv::threshold(small, mask, options.magnitude * u.frame, 255, cv::THRESH_BINARY);
  mask.convertTo(mask, CV_8U);
  if (const int close = u.Kernel(options.close); close > 1) {
    cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(close, close)));
  }
  mask = SplitAlongValleys(mask, options.split);
  std::vector<Detection> boxes =
      ComponentsToBoxes(mask, small, u.Area(options.min_area),
                        options.mass ? ComponentScore::kSum : ComponentScore::kMean, 1.0 / u.resize);
  // In reference units: magnitudes over u.frame, each working pixel
  // 1 / u.work^2 reference pixels.
  const double unit = options.mass ? 1000.0 * u.work * u.work * u.frame : u.frame;
  for (Detection& d : boxes) d.score /= unit;
  return boxes;
}

}  // namespace avdet::baselines
