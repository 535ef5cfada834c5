#include "avdet/baselines/frame_source.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/videoio.hpp>
#include <opencv2/videoio/registry.hpp>

#include <algorithm>
#include <cstdlib>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>

#include "avdet/core/error.h"
#include "avdet/io/image_decode.h"
#include "avdet/io/input_file.h"
#include "avdet/io/image_sequence.h"
#include "avdet/io/json_text.h"

namespace avdet::baselines {
namespace fs = std::filesystem;
namespace {

bool IsImage(const fs::path& p) { return IsFrameImage(p.string()); }

// A video's frame rate as its container states it, 0 when it does not.
double VideoFps(const std::string& path) {
  cv::VideoCapture capture = OpenVideo(path);
  const double fps = capture.get(cv::CAP_PROP_FPS);
  return std::isfinite(fps) && fps > 0 && fps <= 1e6 ? fps : 0.0;
}

// The last run of digits in a name, if any.
std::optional<long long> LastNumber(const std::string& name) {
  size_t end = name.size();
  while (end > 0 && !std::isdigit(static_cast<unsigned char>(name[end - 1]))) --end;
  if (end == 0) return std::nullopt;
  size_t begin = end;
  while (begin > 0 && std::isdigit(static_cast<unsigned char>(name[begin - 1]))) --begin;
  if (end - begin > 18) return std::nullopt;
  return std::stoll(name.substr(begin, end - begin));
}

bool HasDigits(const std::string& name) {
  return std::any_of(name.begin(), name.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); });
}

// OpenCV's log silenced while it lives (a backend that cannot read a file
// says so on stderr; the caller's InputError is the one line).
class QuietOpenCv {
 public:
  QuietOpenCv() : level_(cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT)) {}
  ~QuietOpenCv() { cv::utils::logging::setLogLevel(level_); }
  QuietOpenCv(const QuietOpenCv&) = delete;
  QuietOpenCv& operator=(const QuietOpenCv&) = delete;

 private:
  cv::utils::logging::LogLevel level_;
};

}  // namespace

cv::VideoCapture OpenVideo(const std::string& path) {
  // A missing path would otherwise be tried by every capture backend,
  // cameras included, before OpenCV gives up.
  OpenInputFile(path, "a video file", /*binary=*/true);
  // FFmpeg's own log ("moov atom not found"): quiet (AV_LOG_QUIET), read by
  // OpenCV when it first starts FFmpeg; a user's setting is kept.
  static std::once_flag quiet_ffmpeg;
  std::call_once(quiet_ffmpeg, [] { setenv("OPENCV_FFMPEG_LOGLEVEL", "-8", /*overwrite=*/0); });
  cv::VideoCapture capture;
  {
    const QuietOpenCv quiet;
    if (cv::videoio_registry::hasBackend(cv::CAP_FFMPEG)) {
      // FFmpeg, then OpenCV's own MJPEG reader; never GStreamer, whose
      // plugins print their own lines.
      if (!capture.open(path, cv::CAP_FFMPEG)) capture.open(path, cv::CAP_OPENCV_MJPEG);
    } else {
      capture.open(path, cv::CAP_ANY);
    }
  }
  if (!capture.isOpened()) throw InputError(path, "", "cannot open the video (not a video file OpenCV can read)");
  const double width = capture.get(cv::CAP_PROP_FRAME_WIDTH), height = capture.get(cv::CAP_PROP_FRAME_HEIGHT);
  if (width > 0 && height > 0) {
    const std::string problem = ImagePixelsProblem(static_cast<int64_t>(std::min(width, 1e15)),
                                                   static_cast<int64_t>(std::min(height, 1e15)), kMaxFramePixels);
    if (!problem.empty()) throw InputError(path, "", "its frames: " + problem);
  }
  return capture;
}

cv::Mat ReadFrame(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw InputError(path, "", "frame missing");
  return DecodeImage(path, ImageDecodeMode::kColor, kMaxFramePixels);
}

bool FrameSource::IsValid(std::string* error) const {
  const int sources = !dataset.empty() + !frames.empty() + !video.empty();
  if (sources != 1) return Invalid(error, "give exactly one of --dataset, --frames, --video");
  if (!(gap_s >= 0 && gap_s <= 3600)) return Invalid(error, "--frame-gap must lie in [0, 3600] seconds");
  if (gap_frames < 0 || gap_frames > 1000000) return Invalid(error, "--frame-gap-frames must lie in [0, 1000000]");
  if (!(fps == 0 || (fps > 0 && fps <= 1e6))) return Invalid(error, "--fps must be 0 (unknown) or lie in (0, 1e6]");
  return true;
}

int GapFrames(const FrameSource& source, double fps) {
  if (source.gap_frames > 0) return source.gap_frames;
  if (!(fps > 0)) return 1;
  // The latest frame at least gap_s back: ceil, with a tolerance for rates
  // like 29.97 whose products miss an integer by rounding.
  const double frames = source.gap_s * fps;
  return std::max(1, static_cast<int>(std::ceil(frames - 1e-6)));
}

FramePlan PlanFrames(const FrameSource& source, bool with_first) {
  std::string error;
  if (!source.IsValid(&error)) throw std::invalid_argument(error);
  // Every frame first, so that an `only` key that names none is an error.
  FramePlan plan;
  if (!source.dataset.empty()) {
    plan = PlanDataset(source.dataset, {}, with_first, source.gap_s, source.gap_frames);
  } else if (!source.frames.empty()) {
    plan = PlanDirectory(source.frames, {}, with_first, GapFrames(source, source.fps));
  } else {
    plan = PlanVideo(source.video, {}, with_first, GapFrames(source, source.fps > 0 ? source.fps : VideoFps(source.video)));
  }
  if (source.only.empty()) return plan;
  std::set<std::string> planned;
  for (const FramePair& pair : plan.pairs) planned.insert(pair.key);
  for (const std::string& key : plan.skipped) planned.insert(key);
  for (const std::string& key : source.only) {
    if (!planned.count(key)) {
      throw std::invalid_argument("--only: no frame has the key \"" + key + "\"" +
                                  (planned.empty() ? std::string() : "; keys look like \"" + *planned.begin() + "\""));
    }
  }
  const std::set<std::string> only(source.only.begin(), source.only.end());
  std::erase_if(plan.pairs, [&](const FramePair& pair) { return !only.count(pair.key); });
  std::erase_if(plan.skipped, [&](const std::string& key) { return !only.count(key); });
  return plan;
}

FramePlan PlanDirectory(const std::string& dir, const std::set<std::string>& only, bool with_first, int gap) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(dir, "", "expected a directory of frames");
  struct Entry {
    std::optional<long long> number;
    std::string stem, path;
  };
  std::vector<Entry> entries;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (!e.is_regular_file() || !IsImage(e.path())) continue;
    const std::string stem = e.path().stem().string();
    const std::optional<long long> number = LastNumber(stem);
    if (!number && HasDigits(stem)) {
      throw InputError(e.path().string(), "", "the last number in its name has more than 18 digits; frames are "
                                              "ordered by that number");
    }
    entries.push_back({number, stem, e.path().string()});
  }
  const size_t needed = with_first ? 1u : 2u;
  if (entries.size() < needed) {
    std::string what;
    if (entries.empty()) {
      what = "holds no frame image (";
      for (size_t k = 0; k < kFrameImageExtensions.size(); ++k) what += (k ? ", " : "") + kFrameImageExtensions[k];
      what += ")";
    } else {
      what = "holds one frame image (" + fs::path(entries[0].path).filename().string() + ")";
    }
    throw InputError(dir, "", what + (with_first ? "" : "; this baseline compares each frame with an earlier one "
                                                      "and needs at least two frames"));
  }
  // Natural order: by the last number in the names (img2 before img10),
  // never by bytes; the order must be one: every name numbered or none (then
  // by name), no number twice. By name first, so that a message names the
  // same file on every file system.
  std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) { return a.path < b.path; });
  const auto unnumbered = std::find_if(entries.begin(), entries.end(), [](const Entry& e) { return !e.number; });
  const auto numbered = std::find_if(entries.begin(), entries.end(), [](const Entry& e) { return e.number.has_value(); });
  if (unnumbered != entries.end() && numbered != entries.end()) {
    throw InputError(unnumbered->path, "", "has no number in its name, but " + fs::path(numbered->path).filename().string() +
                                               " has: frames are ordered by the last number in their names, so "
                                               "every frame's name needs one (or none does)");
  }
  std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
    if (a.number && *a.number != *b.number) return *a.number < *b.number;
    return a.stem != b.stem ? a.stem < b.stem : a.path < b.path;
  });
  for (size_t i = 1; i < entries.size(); ++i) {
    if (entries[i].stem == entries[i - 1].stem) {
      throw InputError(entries[i].path, "", "has the same name as " + fs::path(entries[i - 1].path).filename().string() +
                                                " but for its extension: a frame's key is its name without the "
                                                "extension, which must differ");
    }
    if (entries[i].number && *entries[i].number == *entries[i - 1].number) {
      throw InputError(entries[i].path, "", "has the same frame number (" + std::to_string(*entries[i].number) + ") as " +
                                                fs::path(entries[i - 1].path).filename().string() +
                                                ": frames are ordered by the last number in their names, which "
                                                "must differ");
    }
  }
  FramePlan plan;
  // Without a partner the first frame gets no boxes: it is listed.
  if (!with_first && (only.empty() || only.count(entries[0].stem))) plan.skipped.push_back(entries[0].stem);
  for (size_t i = with_first ? 0 : 1; i < entries.size(); ++i) {
    if (!only.empty() && !only.count(entries[i].stem)) continue;
    const size_t back = std::min(i, static_cast<size_t>(std::max(gap, 1)));  // the earliest frame for the first ones
    plan.pairs.push_back({entries[i].stem, i > 0 ? entries[i - back].path : std::string(), entries[i].path, "", {}});
  }
  return plan;
}

FramePlan PlanVideo(const std::string& path, const std::set<std::string>& only, bool with_first, int gap) {
  cv::VideoCapture capture = OpenVideo(path);
  // The container's count, bounded before the plan holds a pair per frame.
  const double claimed = capture.get(cv::CAP_PROP_FRAME_COUNT);
  const long long file_size = InputFileSize(path);
  const long long most = file_size > 0 ? std::min(kMaxVideoFrames, file_size) : kMaxVideoFrames;
  if (claimed > static_cast<double>(most)) {
    throw InputError(path, "header",
                     "claims " + std::to_string(static_cast<long long>(std::min(claimed, 9e18))) + " frames" +
                         (most < kMaxVideoFrames ? " in a file of " + std::to_string(file_size) + " bytes"
                                                 : "; a video may have at most " + std::to_string(kMaxVideoFrames)));
  }
  long long count = claimed > 0 ? static_cast<long long>(claimed) : 0;
  if (count <= 0) {  // some containers do not say: count by reading
    count = 0;
    cv::Mat frame;
    while (capture.read(frame)) {
      if (++count > kMaxVideoFrames) {
        throw InputError(path, "", "has more than " + std::to_string(kMaxVideoFrames) + " frames, the most a video may have");
      }
    }
  }
  if (count < (with_first ? 1 : 2)) throw InputError(path, "", with_first ? "holds no frame" : "needs at least two frames");
  FramePlan plan;
  plan.video = path;
  if (!with_first && (only.empty() || only.count("0"))) plan.skipped.push_back("0");  // no partner: no boxes
  for (long long i = with_first ? 0 : 1; i < count; ++i) {
    const std::string key = std::to_string(i);
    if (!only.empty() && !only.count(key)) continue;
    const long long back = std::min<long long>(i, std::max(gap, 1));
    plan.pairs.push_back({key, i > 0 ? "#" + std::to_string(i - back) : std::string(), "#" + key, "", {}});
  }
  return plan;
}

FramePlan PlanDataset(const std::string& dataset_dir, const std::set<std::string>& only, bool with_first,
                      double gap_s, int gap_frames) {
  const fs::path test = fs::path(dataset_dir) / "test";
  const fs::path train = fs::path(dataset_dir) / "train";
  std::error_code ec;
  if (!fs::is_directory(test, ec)) throw InputError(dataset_dir, "", "expected test/<scene>/ (the published layout)");
  FramePlan plan;
  std::vector<fs::path> scenes;
  for (const auto& e : fs::directory_iterator(test, ec)) {
    if (e.is_directory()) scenes.push_back(e.path());
  }
  std::sort(scenes.begin(), scenes.end());
  for (const fs::path& scene_dir : scenes) {
    const std::string scene = scene_dir.filename().string();
    if (!IsUtf8(scene)) {  // a key's scene goes into JSON outputs
      throw InputError(PrintableText(scene_dir.string()), "", "the scene folder's name is not UTF-8 text: rename it");
    }
    const fs::path sequence = train / scene / "eval" / "cam0_rectified";
    std::map<long long, std::pair<std::optional<int64_t>, std::string>> frames;  // number -> timestamp, path
    if (fs::is_directory(sequence, ec)) {
      for (const Frame& f : ListFrames(sequence.string())) {
        frames[f.name.number] = {f.name.timestamp, f.path};
      }
    }
    std::vector<std::pair<long long, fs::path>> tests;
    std::set<std::string> annotated, imaged;  // stems of the .xml files and of the images
    for (const auto& e : fs::directory_iterator(scene_dir, ec)) {
      if (!e.is_regular_file()) continue;
      if (e.path().extension() == ".xml") annotated.insert(e.path().stem().string());
      if (!IsImage(e.path())) continue;
      const auto name = ParseFrameName(e.path().stem().string());
      if (!name) continue;
      tests.push_back({name->number, e.path()});
      imaged.insert(e.path().stem().string());
    }
    // An annotated test image that is missing would be scored as missed
    // vehicles without a word: it stops the run, as a missing frame does.
    for (const std::string& stem : annotated) {
      if (!imaged.count(stem) && ParseFrameName(stem) && (only.empty() || only.count(scene + "/" + stem))) {
        throw InputError((scene_dir / (stem + ".xml")).string(), "", "its test image " + stem + ".jpg is missing");
      }
    }
    std::sort(tests.begin(), tests.end());
    std::optional<long long> last_planned;  // number of the scene's previous planned image
    for (const auto& [number, path] : tests) {
      const std::string key = scene + "/" + path.stem().string();
      if (!only.empty() && !only.count(key)) continue;
      const auto it = frames.lower_bound(number);
      if (it == frames.begin()) {  // the recording's first frame: nothing to compare with
        if (with_first) {
          plan.pairs.push_back({key, std::string(), path.string(), scene, {}});
          last_planned = number;
        } else {
          plan.skipped.push_back(key);
        }
        continue;
      }
      auto prev = std::prev(it);
      const auto name = ParseFrameName(path.stem().string());
      if (name && name->timestamp && prev->second.first && *prev->second.first > *name->timestamp) {
        throw InputError(prev->second.second, "", "its timestamp is later than the test image's " + path.string());
      }
      // gap_s back by the timestamps: the latest earlier frame at least
      // that far back, the earliest when none is.
      for (int k = 1; k < gap_frames && prev != frames.begin(); ++k) --prev;
      if (gap_frames <= 0 && gap_s > 0 && name && name->timestamp && prev->second.first) {
        const double ticks = gap_s / SecondsPerTick(DetectTimestampUnit(*name->timestamp));
        while (prev != frames.begin() && prev->second.first &&
               static_cast<double>(*name->timestamp - *prev->second.first) < ticks) {
          --prev;
        }
      }
      // The test image itself is the current frame: its pixels are the ones annotated.
      FramePair pair{key, prev->second.second, path.string(), scene, {}};
      for (auto f = last_planned ? frames.upper_bound(*last_planned) : frames.begin();
           f != frames.end() && f->first < number; ++f) {
        pair.between_refs.push_back(f->second.second);
      }
      plan.pairs.push_back(std::move(pair));
      last_planned = number;
    }
  }
  if (plan.pairs.empty() && plan.skipped.empty()) throw InputError(dataset_dir, "", "no test image found under test/<scene>/");
  return plan;
}

}  // namespace avdet::baselines
