// Finding a prediction's ground-truth image from the key a results file
// gives it.
//
// A prediction's image is found by, in order:
//   1. an integer image_id: the COCO image id (ground truth with ids);
//   2. a string key: the exact image key (VOC "<scene>/img_<n>_<t>", a YOLO
//      stem, a COCO file_name without its extension), then the key with its
//      extension removed (a COCO file_name as written);
//   3. the key with its directories and extension removed (a bare stem, as
//      Ultralytics writes it), against the stems of the ground truth's keys,
//      where exactly one image has that stem;
//   4. an integer image_id against ground truth without ids (VOC, YOLO):
//      the image whose stem is a number equal to it (Ultralytics writes
//      int("00001") = 1), where exactly one image has that number;
//   5. (results readers) an Ultralytics "file_name" member, by rules 2-3,
//      when image_id finds nothing.
// An ambiguous match (a stem or number shared by several images) is an
// InputError naming the candidates. COCO ground truth that repeats a
// file_name cannot be addressed by string keys at all: the first string
// lookup is an InputError naming the ground-truth file and the two images
// (integer ids remain fine).
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "avdet/core/dataset.h"

namespace avdet {

// The file `dir`/`name``suffix` for a name read from an input (an image
// key: heatmaps/<key>.npy, flow/<key>.flo), kept inside `dir`: `name` must
// be a relative path of '/'-separated components, none of them empty, "."
// or ".." (so no leading '/', no "//", no trailing '/'), without NUL bytes.
// The rule is lexical: a symbolic link inside `dir` is followed, as its
// owner put it there; what a data file names cannot climb out. Otherwise
// throws InputError(`source`, `where`, ...) quoting the name; an empty
// `source` names `dir`.
std::string PathInside(const std::string& dir, std::string_view name, std::string_view suffix = {},
                       const std::string& source = {}, const std::string& where = {});
// Why `name` cannot name a file inside a folder by the rule above; empty
// when it can.
std::string NameOutsideReason(std::string_view name);

// "dir/name.jpg" -> "name": the part after the last '/', without extension.
std::string_view KeyStem(std::string_view key);
// "dir/name.jpg" -> "dir/name": the extension removed (a dot after the last '/').
std::string_view StripKeyExtension(std::string_view key);

class ImageKeyResolver {
 public:
  explicit ImageKeyResolver(const GroundTruthSet& gt) : gt_(gt) {}

  // Rules 1 and 4. nullopt: no such image. `file` and `where` place an
  // ambiguity error (the results file and the JSON path of the key);
  // `where` is called only for that error.
  using Where = std::function<std::string()>;
  std::optional<size_t> ById(int64_t id, const std::string& file, const Where& where) const;
  std::optional<size_t> ById(int64_t id, const std::string& file, const std::string& where) const {
    return ById(id, file, Where([&] { return where; }));
  }
  // Rules 2 and 3.
  std::optional<size_t> ByKey(std::string_view key, const std::string& file, const Where& where) const;
  std::optional<size_t> ByKey(std::string_view key, const std::string& file, const std::string& where) const {
    return ByKey(key, file, Where([&] { return where; }));
  }

 private:
  void BuildStems() const;
  void BuildNumbers() const;
  void CheckUniqueKeys() const;

  const GroundTruthSet& gt_;
  // Built on first use: images by stem, and by numeric stem; a value of
  // SIZE_MAX marks a stem or number several images share.
  mutable bool stems_built_ = false, numbers_built_ = false, keys_checked_ = false;
  mutable std::unordered_map<std::string_view, size_t> stems_;
  mutable std::unordered_map<int64_t, size_t> numbers_;
};

}  // namespace avdet
