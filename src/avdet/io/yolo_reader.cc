#include "avdet/io/yolo_reader.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <regex>
#include <sstream>
#include <string_view>
#include <unordered_map>
#include <unordered_set>
#include <utility>

#include "avdet/core/error.h"
#include "avdet/core/parallel.h"
#include "avdet/io/image_size.h"
#include "avdet/io/input_file.h"
#include "avdet/io/json_text.h"
#include "avdet/io/yolo_text.h"
#include "avdet/io/text_file.h"

namespace avdet {

using namespace yolo_text;  // NOLINT: the YOLO readers' shared helpers

namespace {

namespace fs = std::filesystem;

// The line of the first row that repeats an earlier one, compared as
// float32 the way Ultralytics (numpy.unique on its float32 label array)
// does, with the line it repeats; nullopt if none.
std::optional<std::pair<int, int>> RepeatedRow(const std::vector<Row>& rows) {
  if (rows.size() < 2) return std::nullopt;
  struct Key {
    float v[5];
    int line;
  };
  std::vector<Key> keys;
  keys.reserve(rows.size());
  for (const Row& r : rows) {
    keys.push_back({{static_cast<float>(r.class_index), static_cast<float>(r.value[0]),
                     static_cast<float>(r.value[1]), static_cast<float>(r.value[2]),
                     static_cast<float>(r.value[3])},
                    r.line});
  }
  const auto less = [](const Key& a, const Key& b) {
    for (int k = 0; k < 5; ++k) {
      if (a.v[k] != b.v[k]) return a.v[k] < b.v[k];
    }
    return a.line < b.line;
  };
  std::sort(keys.begin(), keys.end(), less);
  const auto same = [&](size_t a, size_t b) { return std::equal(keys[a].v, keys[a].v + 5, keys[b].v); };
  std::optional<std::pair<int, int>> first;
  for (size_t i = 1; i < keys.size(); ++i) {
    // The second row of a run of equal rows (sorted by line within it).
    if (same(i, i - 1) && (i < 2 || !same(i - 1, i - 2))) {
      if (!first || keys[i].line < first->first) first = std::pair(keys[i].line, keys[i - 1].line);
    }
  }
  return first;
}

// The images of a directory by stem: the file name, and a second one when
// two images share the stem.
struct ImageIndex {
  std::unordered_map<std::string, std::pair<std::string, std::string>> by_stem;
};

ImageIndex IndexImages(const std::string& images_dir, const std::string& labels_dir) {
  std::error_code ec;
  if (!fs::is_directory(images_dir, ec)) {
    throw InputError(images_dir, "",
                     "expected the directory of the images of the labels in " + labels_dir +
                         " (the Ultralytics pairing of labels/ with images/; name another with the images "
                         "directory option)");
  }
  ImageIndex index;
  for (auto it = fs::directory_iterator(images_dir, ec); !ec && it != fs::directory_iterator(); it.increment(ec)) {
    const fs::path& p = it->path();
    if (!IsSupportedImageExtension(p.extension().string())) continue;
    std::error_code type_ec;
    if (it->is_directory(type_ec)) continue;
    auto [slot, inserted] = index.by_stem.try_emplace(p.stem().string());
    std::string name = p.filename().string();
    if (inserted) {
      slot->second.first = std::move(name);
    } else if (slot->second.second.empty()) {
      // Keep the pair in byte order, for a stable message.
      if (name < slot->second.first) std::swap(name, slot->second.first);
      slot->second.second = std::move(name);
    }
  }
  if (ec) throw InputError(images_dir, "", "cannot list the directory: " + ec.message());
  return index;
}

std::string JoinPath(const std::string& dir, const std::string& name) {
  return (fs::path(dir) / name).string();
}

}  // namespace

std::string YoloImagesDir(const std::string& labels_dir) {
  const auto replace_last_labels = [](const fs::path& path) -> std::optional<std::string> {
    const std::vector<fs::path> parts(path.begin(), path.end());
    size_t last = parts.size();
    for (size_t i = 0; i < parts.size(); ++i) {
      if (parts[i] == "labels") last = i;
    }
    if (last == parts.size()) return std::nullopt;
    fs::path out;
    for (size_t i = 0; i < parts.size(); ++i) out /= i == last ? fs::path("images") : parts[i];
    return out.string();
  };
  if (auto dir = replace_last_labels(fs::path(labels_dir))) return *dir;
  // "." inside data/labels/test: the same rule on the absolute path.
  std::error_code ec;
  const fs::path absolute = fs::absolute(labels_dir, ec).lexically_normal();
  if (!ec) {
    if (auto dir = replace_last_labels(absolute)) return *dir;
  }
  throw InputError(labels_dir, "",
                   "no path component is named \"labels\", so the images directory cannot be found by the "
                   "Ultralytics convention (labels/ beside images/); name it with the images directory option");
}

GroundTruthSet ReadYoloLabels(const std::string& labels_dir, const YoloReadOptions& options) {
  std::vector<std::string> names;
  if (!options.names_path.empty()) names = ReadYoloNames(options.names_path);
  // The two directories are listed at once; their errors come in the order
  // of a listing one after the other.
  std::string images_dir;
  std::exception_ptr images_dir_error;
  try {
    images_dir = options.images_dir.empty() ? YoloImagesDir(labels_dir) : options.images_dir;
  } catch (...) {
    images_dir_error = std::current_exception();
  }
  ImageIndex index;
  std::exception_ptr index_error, files_error;
  std::vector<std::pair<std::string, std::string>> files;
  ParallelFor(2, 2, [&](size_t share) {
    try {
      if (share == 0 && !images_dir_error) index = IndexImages(images_dir, labels_dir);
      if (share == 1) files = ListTextFiles(labels_dir, "YOLO label files (<stem>.txt)");
    } catch (...) {
      (share == 0 ? index_error : files_error) = std::current_exception();
    }
  });
  if (files_error) std::rethrow_exception(files_error);
  if (files.empty()) throw InputError(labels_dir, "", "no .txt label file found");
  if (images_dir_error) std::rethrow_exception(images_dir_error);
  if (index_error) std::rethrow_exception(index_error);
  // An image without a label file is an image without objects, as
  // Ultralytics counts it: it joins the set with an empty label path.
  {
    std::unordered_set<std::string> labelled;
    labelled.reserve(files.size());
    for (const auto& file : files) labelled.insert(file.first);
    const size_t before = files.size();
    for (const auto& entry : index.by_stem) {
      if (!labelled.contains(entry.first)) files.emplace_back(entry.first, std::string());
    }
    if (files.size() != before) std::sort(files.begin(), files.end());
  }

  const RowFormat format{5, "class cx cy w h", names.size(), &options.names_path};
  struct FileResult {
    ImageSize size;
    std::vector<Row> rows;
    std::optional<std::pair<int, int>> repeat;  // (line, line it repeats)
  };
  struct Buffers {
    std::string text;
  };
  std::vector<FileResult> results(files.size());
  ForEachFile<Buffers>(files.size(), [&](size_t i, Buffers& buffers) {
    const auto& [stem, label_path] = files[i];
    const auto found = index.by_stem.find(stem);
    if (found == index.by_stem.end()) {
      throw InputError(label_path, "",
                       "no image " + stem + ".jpg, .jpeg or .png (extension in any case) in " + images_dir);
    }
    if (!found->second.second.empty()) {
      throw InputError(label_path.empty() ? images_dir : label_path, "",
                       "two images have the stem " + stem + " in " + images_dir + ": " + found->second.first + " and " +
                           found->second.second);
    }
    FileResult& result = results[i];
    if (!label_path.empty()) {
      ReadBoundedTextFile(label_path, "a YOLO label file", kMaxYoloTextFileBytes, &buffers.text);
      ParseRows(label_path, buffers.text, format, &result.rows);
    }
    result.size = ReadImageSize(JoinPath(images_dir, found->second.first));
    result.repeat = RepeatedRow(result.rows);
  });

  std::vector<ImageInfo> images(files.size());
  std::vector<Detection> boxes;
  std::vector<uint32_t> offsets = {0};
  offsets.reserve(files.size() + 1);
  size_t num_boxes = 0;
  for (const FileResult& result : results) num_boxes += result.rows.size();
  if (num_boxes > UINT32_MAX) throw InputError(labels_dir, "", "more than 2^32 - 1 boxes");
  boxes.reserve(num_boxes);
  int max_class = -1;
  size_t files_with_repeats = 0;
  std::string first_repeat;
  for (size_t i = 0; i < files.size(); ++i) {
    FileResult& result = results[i];
    ImageInfo& info = images[i];
    info.key = files[i].first;
    info.width = result.size.width;
    info.height = result.size.height;
    const double W = result.size.width, H = result.size.height;
    for (const Row& r : result.rows) {
      Detection d;
      d.box = Box{(r.value[0] - r.value[2] / 2) * W, (r.value[1] - r.value[3] / 2) * H, r.value[2] * W,
                  r.value[3] * H};
      d.score = 1.0;
      d.label = r.class_index;
      d.area = -1.0;
      boxes.push_back(d);
      max_class = std::max(max_class, r.class_index);
    }
    if (result.repeat && files_with_repeats++ == 0) {
      first_repeat = files[i].second + " line " + std::to_string(result.repeat->first) + " repeats line " +
                     std::to_string(result.repeat->second);
    }
    offsets.push_back(static_cast<uint32_t>(boxes.size()));
    std::vector<Row>().swap(result.rows);
  }

  GroundTruthSet gt;
  gt.source = GroundTruthSource::kYolo;
  gt.path = labels_dir;
  if (names.empty()) {
    for (int k = 0; k <= max_class; ++k) gt.class_names.push_back(std::to_string(k));
  } else {
    gt.class_names = std::move(names);
  }
  if (files_with_repeats > 0) {
    gt.notes.push_back(std::to_string(files_with_repeats) + " YOLO label file" + (files_with_repeats > 1 ? "s" : "") +
                       " repeat a row (first: " + first_repeat +
                       "); Ultralytics keeps one of each repeated row, avdet keeps every row");
  }
  gt.Assign(std::move(images), std::move(boxes), std::move(offsets));
  return gt;
}

}  // namespace avdet
