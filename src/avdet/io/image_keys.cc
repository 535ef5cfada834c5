#include "avdet/io/image_keys.h"

#include <algorithm>
#include <charconv>
#include <limits>

#include "avdet/core/error.h"

namespace avdet {
namespace {

constexpr size_t kAmbiguous = std::numeric_limits<size_t>::max();

// Up to three images whose `match` holds, for a message.
template <typename Match>
std::string Candidates(const GroundTruthSet& gt, Match&& match) {
  std::string out;
  size_t shown = 0, total = 0;
  for (size_t i = 0; i < gt.NumImages(); ++i) {
    if (!match(gt.images()[i])) continue;
    ++total;
    if (shown == 3) continue;
    out += (shown++ ? ", \"" : "\"") + PrintableText(gt.images()[i].key) + "\"";
    if (gt.images()[i].id) out += " (id " + std::to_string(*gt.images()[i].id) + ")";
  }
  if (total > shown) out += " and " + std::to_string(total - shown) + " more";
  return out;
}

}  // namespace

std::string NameOutsideReason(std::string_view name) {
  if (name.empty()) return "an empty name";
  if (name.find('\0') != std::string_view::npos) return "a NUL byte";
  if (name.front() == '/') return "an absolute path";
  for (size_t begin = 0;;) {
    const size_t end = std::min(name.find('/', begin), name.size());
    const std::string_view part = name.substr(begin, end - begin);
    if (part.empty()) return "an empty path component";
    if (part == "." || part == "..") return "a \"" + std::string(part) + "\" component";
    if (end == name.size()) return "";
    begin = end + 1;
  }
}

std::string PathInside(const std::string& dir, std::string_view name, std::string_view suffix,
                       const std::string& source, const std::string& where) {
  if (const std::string why = NameOutsideReason(name); !why.empty()) {
    throw InputError(source.empty() ? dir : source, where,
                     "the name \"" + PrintableText(name.substr(0, 200)) + (name.size() > 200 ? "...\"" : "\"") +
                         " has " + why + ", so it would name a file outside " + dir +
                         "; a name must be a relative path inside the folder");
  }
  std::string path = dir;
  if (path.empty()) path = ".";
  if (path.back() != '/') path += '/';
  path.append(name);
  path.append(suffix);
  return path;
}

std::string_view KeyStem(std::string_view key) {
  const size_t slash = key.rfind('/');
  if (slash != std::string_view::npos) key.remove_prefix(slash + 1);
  const size_t dot = key.rfind('.');
  if (dot != std::string_view::npos && dot > 0) key = key.substr(0, dot);
  return key;
}

std::string_view StripKeyExtension(std::string_view key) {
  const size_t dot = key.rfind('.');
  const size_t slash = key.rfind('/');
  if (dot == std::string_view::npos || (slash != std::string_view::npos && dot < slash)) return key;
  return key.substr(0, dot);
}

void ImageKeyResolver::BuildStems() const {
  stems_built_ = true;
  stems_.reserve(gt_.NumImages());
  for (size_t i = 0; i < gt_.NumImages(); ++i) {
    const auto [it, inserted] = stems_.emplace(KeyStem(gt_.images()[i].key), i);
    if (!inserted) it->second = kAmbiguous;
  }
}

void ImageKeyResolver::BuildNumbers() const {
  numbers_built_ = true;
  for (size_t i = 0; i < gt_.NumImages(); ++i) {
    const std::string_view stem = KeyStem(gt_.images()[i].key);
    int64_t value = 0;
    const auto [end, ec] = std::from_chars(stem.data(), stem.data() + stem.size(), value);
    if (ec != std::errc() || end != stem.data() + stem.size() || stem.empty() || stem[0] == '-') continue;
    const auto [it, inserted] = numbers_.emplace(value, i);
    if (!inserted) it->second = kAmbiguous;
  }
}

void ImageKeyResolver::CheckUniqueKeys() const {
  keys_checked_ = true;
  const auto duplicate = gt_.FirstDuplicateKey();
  if (!duplicate) return;
  const ImageInfo& a = gt_.images()[duplicate->first];
  const ImageInfo& b = gt_.images()[duplicate->second];
  std::string ids;
  if (a.id && b.id) ids = " (ids " + std::to_string(*a.id) + " and " + std::to_string(*b.id) + ")";
  throw InputError(gt_.path, "images",
                   "two images share the file name \"" + PrintableText(a.key) + "\"" + ids +
                       ", so string image keys cannot name them; use integer image ids in the predictions");
}

std::optional<size_t> ImageKeyResolver::ById(int64_t id, const std::string& file, const Where& where) const {
  if (gt_.HasIds()) return gt_.FindById(id);
  if (!numbers_built_) BuildNumbers();
  const auto it = numbers_.find(id);
  if (it == numbers_.end()) return std::nullopt;
  if (it->second == kAmbiguous) {
    throw InputError(file, where(),
                     "image id " + std::to_string(id) + " matches the numeric stems of several images: " +
                         Candidates(gt_, [&](const ImageInfo& info) {
                           const std::string_view stem = KeyStem(info.key);
                           int64_t v = 0;
                           const auto [end, ec] = std::from_chars(stem.data(), stem.data() + stem.size(), v);
                           return ec == std::errc() && end == stem.data() + stem.size() && v == id;
                         }));
  }
  return it->second;
}

std::optional<size_t> ImageKeyResolver::ByKey(std::string_view key, const std::string& file,
                                              const Where& where) const {
  if (!keys_checked_) CheckUniqueKeys();
  if (auto image = gt_.FindByKey(key)) return image;
  const std::string_view stripped = StripKeyExtension(key);
  if (stripped.size() != key.size()) {
    if (auto image = gt_.FindByKey(stripped)) return image;
  }
  if (!stems_built_) BuildStems();
  const std::string_view stem = KeyStem(key);
  const auto it = stems_.find(stem);
  if (it == stems_.end()) return std::nullopt;
  if (it->second == kAmbiguous) {
    throw InputError(file, where(),
                     "image key \"" + PrintableText(key) + "\" matches several images by its stem \"" +
                         PrintableText(stem) + "\": " +
                         Candidates(gt_, [&](const ImageInfo& info) { return KeyStem(info.key) == stem; }) +
                         "; give the full key");
  }
  return it->second;
}

}  // namespace avdet
