// Image sequences named as the dataset names them, img_<number>_<timestamp>,
// and their times.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace avdet {

// The extensions a frame image may have (compared in any case): what every
// frame listing accepts (ListFrames here, the baselines' frame sources) and
// what an output may never replace in a folder of frames.
inline const std::vector<std::string> kFrameImageExtensions = {".jpg", ".jpeg", ".png", ".bmp", ".tif", ".tiff"};

// True when the extension of `path`, in any case, is one of kFrameImageExtensions.
bool IsFrameImage(const std::string& path);

struct FrameName {
  int64_t number = 0;
  std::optional<int64_t> timestamp;  // absent in names like img_<number>
};

// Parses "img_<number>_<timestamp>" or "img_<number>" (the stem, without
// extension); nullopt when the stem has another form.
std::optional<FrameName> ParseFrameName(std::string_view stem);

struct Frame {
  std::string path;  // the image file
  std::string stem;  // its name without extension
  FrameName name;
};

// The frame images (IsFrameImage) in `dir` named img_<number>[_<timestamp>],
// sorted by number. Throws InputError naming `dir` when it is not a
// directory, holds none, or two share a number.
std::vector<Frame> ListFrames(const std::string& dir);

enum class TimestampUnit { kAuto, kSeconds, kMilliseconds, kMicroseconds, kNanoseconds };
std::optional<TimestampUnit> TimestampUnitFromName(std::string_view name);
std::string_view TimestampUnitName(TimestampUnit unit);

// The unit of integer epoch timestamps, from their number of digits:
// up to 11 digits seconds, 12-14 milliseconds, 15-17 microseconds, more
// nanoseconds (dates from 1973 to 2286 have 10 digits in seconds).
TimestampUnit DetectTimestampUnit(int64_t timestamp);
double SecondsPerTick(TimestampUnit unit);

// How image times relative to the recording's start are found.
struct FrameTimeOptions {
  // From the timestamps in the names (time of the first image = offset), or,
  // with frame_rate > 0, from the numbers: t = number / frame_rate + offset.
  TimestampUnit unit = TimestampUnit::kAuto;  // of the timestamps in the names
  double frame_rate = 0;  // Hz: 0 (use the timestamps) or 1e-3..1e6
  double offset_s = 0;    // seconds, within +-1e7

  bool IsValid(std::string* error) const;
};

// The times in seconds; throws InputError naming `where` when a frame has
// no timestamp and no frame rate is given.
std::vector<double> FrameTimes(const std::vector<Frame>& frames, const FrameTimeOptions& options,
                               const std::string& where, TimestampUnit* unit_used = nullptr);

}  // namespace avdet
