#include "avdet/io/image_sequence.h"

#include <algorithm>
#include <charconv>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "avdet/core/enum_names.h"
#include "avdet/core/error.h"

namespace avdet {
namespace {

bool ParseDigits(std::string_view s, int64_t* out) {
  if (s.empty() || s.size() > 19) return false;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), *out);
  return ec == std::errc() && end == s.data() + s.size() && s.front() != '-' && s.front() != '+';
}

}  // namespace

std::optional<FrameName> ParseFrameName(std::string_view stem) {
  if (!stem.starts_with("img_")) return std::nullopt;
  stem.remove_prefix(4);
  FrameName name;
  const size_t underscore = stem.find('_');
  if (!ParseDigits(stem.substr(0, underscore), &name.number)) return std::nullopt;
  if (underscore != std::string_view::npos) {
    int64_t ts;
    if (!ParseDigits(stem.substr(underscore + 1), &ts)) return std::nullopt;
    name.timestamp = ts;
  }
  return name;
}

bool IsFrameImage(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return std::find(kFrameImageExtensions.begin(), kFrameImageExtensions.end(), ext) != kFrameImageExtensions.end();
}

std::vector<Frame> ListFrames(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(dir, "", "expected a directory of images");
  std::vector<Frame> frames;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (!entry.is_regular_file() || !IsFrameImage(entry.path().string())) continue;
    const std::string stem = entry.path().stem().string();
    const auto name = ParseFrameName(stem);
    if (!name) {
      // img_<digits>_<digits> whose digits do not fit: said, not skipped.
      const std::string_view rest = std::string_view(stem).substr(stem.starts_with("img_") ? 4 : 0);
      const bool digits = stem.starts_with("img_") && !rest.empty() && rest.front() != '_' && rest.back() != '_' &&
                          std::count(rest.begin(), rest.end(), '_') <= 1 &&
                          std::all_of(rest.begin(), rest.end(), [](char c) { return c == '_' || (c >= '0' && c <= '9'); });
      if (digits) {
        throw InputError(entry.path().string(), "", "the number or timestamp in its name does not fit in 64 bits");
      }
      continue;
    }
    frames.push_back(Frame{entry.path().string(), stem, *name});
  }
  if (ec) throw InputError(dir, "", "cannot list directory: " + ec.message());
  if (frames.empty()) throw InputError(dir, "", "no image named img_<number>_<timestamp> found");
  std::sort(frames.begin(), frames.end(),
            [](const Frame& a, const Frame& b) { return a.name.number < b.name.number; });
  for (size_t i = 1; i < frames.size(); ++i) {
    if (frames[i].name.number == frames[i - 1].name.number) {
      throw InputError(dir, frames[i].stem, "two images share the number " +
                                                std::to_string(frames[i].name.number) + " (" +
                                                frames[i - 1].stem + ")");
    }
  }
  return frames;
}

namespace {

constexpr EnumName<TimestampUnit> kTimestampUnitNames[] = {
    {TimestampUnit::kAuto, "auto"},          {TimestampUnit::kSeconds, "s"},
    {TimestampUnit::kMilliseconds, "ms"},    {TimestampUnit::kMicroseconds, "us"},
    {TimestampUnit::kNanoseconds, "ns"}};

}  // namespace

std::optional<TimestampUnit> TimestampUnitFromName(std::string_view name) { return ValueOf(kTimestampUnitNames, name); }

std::string_view TimestampUnitName(TimestampUnit unit) { return NameOf(kTimestampUnitNames, unit); }

TimestampUnit DetectTimestampUnit(int64_t timestamp) {
  const int digits = timestamp <= 0 ? 1 : static_cast<int>(std::floor(std::log10(static_cast<double>(timestamp)))) + 1;
  if (digits <= 11) return TimestampUnit::kSeconds;
  if (digits <= 14) return TimestampUnit::kMilliseconds;
  if (digits <= 17) return TimestampUnit::kMicroseconds;
  return TimestampUnit::kNanoseconds;
}

double SecondsPerTick(TimestampUnit unit) {
  switch (unit) {
    case TimestampUnit::kMilliseconds: return 1e-3;
    case TimestampUnit::kMicroseconds: return 1e-6;
    case TimestampUnit::kNanoseconds: return 1e-9;
    default: return 1.0;
  }
}

bool FrameTimeOptions::IsValid(std::string* error) const {
  if (!(frame_rate == 0 || (frame_rate >= 1e-3 && frame_rate <= 1e6))) {
    return Invalid(error, "the frame rate must be 0 (timestamps) or from 0.001 to 1000000 Hz");
  }
  if (!(offset_s >= -1e7 && offset_s <= 1e7)) return Invalid(error, "the time offset must lie within +-1e7 s");
  return true;
}

std::vector<double> FrameTimes(const std::vector<Frame>& frames, const FrameTimeOptions& options,
                               const std::string& where, TimestampUnit* unit_used) {
  if (std::string error; !options.IsValid(&error)) throw std::invalid_argument(error);
  std::vector<double> times;
  times.reserve(frames.size());
  if (options.frame_rate > 0) {
    for (const Frame& f : frames) {
      times.push_back(static_cast<double>(f.name.number) / options.frame_rate + options.offset_s);
    }
    return times;
  }
  if (frames.empty()) return times;
  for (const Frame& f : frames) {
    if (!f.name.timestamp) {
      throw InputError(where, f.stem, "the image name has no timestamp; give a frame rate instead");
    }
  }
  const int64_t first = *frames.front().name.timestamp;
  const TimestampUnit unit =
      options.unit == TimestampUnit::kAuto ? DetectTimestampUnit(first) : options.unit;
  if (unit_used) *unit_used = unit;
  const double tick = SecondsPerTick(unit);
  for (const Frame& f : frames) {
    times.push_back(static_cast<double>(*f.name.timestamp - first) * tick + options.offset_s);
  }
  return times;
}

}  // namespace avdet
