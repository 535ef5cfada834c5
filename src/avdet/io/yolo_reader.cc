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
#include <thread>
#include <unordered_map>
#include <unordered_set>
#include <utility>

#include "avdet/core/error.h"
#include "avdet/core/parallel.h"
#include "avdet/io/data_yaml.h"
#include "avdet/io/image_size.h"
#include "avdet/io/input_file.h"
#include "avdet/io/json_text.h"
#include "avdet/io/text_file.h"

namespace avdet {
namespace {

namespace fs = std::filesystem;

// How far past [0, 1] a normalised number may lie (rounding in the writer).
constexpr double kSlack = 1e-9;
constexpr std::string_view kSpace = " \t\r\v\f";

std::string Lower(std::string text) {
  for (char& c : text) c = static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
  return text;
}

std::string_view Trim(std::string_view text) {
  const size_t first = text.find_first_not_of(kSpace);
  if (first == std::string_view::npos) return {};
  return text.substr(first, text.find_last_not_of(kSpace) - first + 1);
}

std::string Quoted(std::string_view text, size_t limit = 60) {
  std::string out = "\"" + PrintableText(text.substr(0, limit));
  return out + (text.size() > limit ? "...\"" : "\"");
}

std::string LineWhere(int line) { return "line " + std::to_string(line); }

// Runs work(i, state) for i in [0, n) on core/parallel's threads (up to 8),
// in blocks of 32 files, each block with its own `State` (reusable
// buffers). When some work throws, the exception of the smallest failing i
// is rethrown, as a loop in order would throw it: a block stops at its
// first failure, and ParallelFor rethrows the lowest block's.
template <typename State, typename Work>
void ForEachFile(size_t n, Work&& work) {
  constexpr size_t kBlock = 32;
  const size_t blocks = (n + kBlock - 1) / kBlock;
  const int threads = static_cast<int>(std::min<size_t>(
      {std::max(1u, std::thread::hardware_concurrency()), 8, (n + 4 * kBlock - 1) / (4 * kBlock)}));
  ParallelFor(blocks, std::max(threads, 1), [&](size_t block) {
    State state;
    for (size_t i = block * kBlock; i < std::min(n, (block + 1) * kBlock); ++i) work(i, state);
  });
}

// Calls visit(line_number, line) for every line of `text`, a CR before the
// LF removed.
template <typename Visit>
void ForEachLine(std::string_view text, Visit&& visit) {
  int number = 0;
  size_t pos = 0;
  while (pos < text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    visit(++number, line);
    pos = end + 1;
  }
}

// ---- rows: "class cx cy w h [conf]" ----

struct Row {
  int class_index = 0;
  double value[5] = {};  // cx, cy, w, h, conf
  int line = 0;
};

// What the rows of one kind of file must look like.
struct RowFormat {
  size_t fields;       // 5 or 6
  const char* layout;  // for messages
  size_t num_names;    // 0: no names file, any class below kMaxYoloClasses
  const std::string* names_path;
};

constexpr const char* kValueNames[5] = {"cx", "cy", "w", "h", "conf"};
constexpr const char* kValueMeanings[5] = {"normalised by the image width", "normalised by the image height",
                                           "normalised by the image width", "normalised by the image height",
                                           "a confidence"};

int ParseClass(const std::string& path, int line, std::string_view field, const RowFormat& format) {
  const bool digits = !field.empty() && field.size() <= 9 &&
                      std::all_of(field.begin(), field.end(), [](char c) { return c >= '0' && c <= '9'; });
  int value = 0;
  if (digits) std::from_chars(field.data(), field.data() + field.size(), value);
  if (!digits || value >= kMaxYoloClasses) {
    throw InputError(path, LineWhere(line),
                     "the class must be a non-negative integer below " + std::to_string(kMaxYoloClasses) +
                         ", found " + Quoted(field));
  }
  if (format.num_names > 0 && static_cast<size_t>(value) >= format.num_names) {
    throw InputError(path, LineWhere(line),
                     "class " + std::to_string(value) + " has no name: " + *format.names_path + " holds " +
                         std::to_string(format.num_names) + " names (classes 0.." +
                         std::to_string(format.num_names - 1) + ")");
  }
  return value;
}

double ParseValue(const std::string& path, int line, std::string_view field, int k) {
  std::string_view digits = field;
  if (digits.size() > 1 && digits[0] == '+' && digits[1] != '-' && digits[1] != '+') digits.remove_prefix(1);
  double value = 0;
  auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (ec == std::errc::result_out_of_range) {
    // Past double's range: the value Python's float() gives (an infinity,
    // refused below, or a number that underflows towards 0).
    const std::string copy(digits.substr(0, static_cast<size_t>(end - digits.data())));
    value = std::strtod(copy.c_str(), nullptr);
    ec = std::errc();
  }
  if (ec != std::errc() || end != digits.data() + digits.size()) {
    throw InputError(path, LineWhere(line),
                     std::string(kValueNames[k]) + " must be a number, found " + Quoted(field));
  }
  if (!std::isfinite(value)) {
    throw InputError(path, LineWhere(line),
                     std::string(kValueNames[k]) + " must be finite, found " + Quoted(field));
  }
  if ((k == 2 || k == 3) && value < 0) {
    throw InputError(path, LineWhere(line),
                     std::string(kValueNames[k]) + " must not be negative, found " + Quoted(field));
  }
  if (value < -kSlack || value > 1 + kSlack) {
    throw InputError(path, LineWhere(line),
                     std::string(kValueNames[k]) + " must lie in [0, 1] (" + kValueMeanings[k] + "), found " +
                         Quoted(field));
  }
  return value;
}

// Appends the rows of `text` (the file at `path`) to *rows.
void ParseRows(const std::string& path, std::string_view text, const RowFormat& format, std::vector<Row>* rows) {
  ForEachLine(text, [&](int number, std::string_view line) {
    std::string_view fields[6];
    size_t count = 0;
    size_t pos = line.find_first_not_of(kSpace);
    while (pos != std::string_view::npos) {
      size_t end = line.find_first_of(kSpace, pos);
      if (end == std::string_view::npos) end = line.size();
      if (count < 6) fields[count] = line.substr(pos, end - pos);
      ++count;
      pos = line.find_first_not_of(kSpace, end);
    }
    if (count == 0) return;  // blank
    if (count != format.fields) {
      std::string what = "expected " + std::to_string(format.fields) + " fields \"" + format.layout + "\"";
      if (format.fields == 6 && count == 5) what += " (a prediction file needs the confidence: save_conf=True)";
      throw InputError(path, LineWhere(number),
                       what + ", found " + std::to_string(count) + ": " + Quoted(Trim(line), 80));
    }
    Row row;
    row.line = number;
    row.class_index = ParseClass(path, number, fields[0], format);
    for (size_t k = 1; k < count; ++k) row.value[k - 1] = ParseValue(path, number, fields[k], static_cast<int>(k - 1));
    rows->push_back(row);
  });
}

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

// ---- directories ----

// The `<stem>.txt` files of `dir` (not recursive, classes.txt left out),
// sorted by stem: (stem, path).
std::vector<std::pair<std::string, std::string>> ListTextFiles(const std::string& dir, const std::string& what) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(dir, "", "expected a directory of " + what);
  std::vector<std::pair<std::string, std::string>> files;
  for (auto it = fs::directory_iterator(dir, ec); !ec && it != fs::directory_iterator(); it.increment(ec)) {
    const fs::path& p = it->path();
    if (p.extension() != ".txt" || p.filename() == "classes.txt") continue;
    std::error_code type_ec;
    if (it->is_directory(type_ec)) continue;
    files.emplace_back(p.stem().string(), p.string());
  }
  if (ec) throw InputError(dir, "", "cannot list the directory: " + ec.message());
  std::sort(files.begin(), files.end());
  return files;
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

// ---- names ----

std::vector<std::string> ReadClassesText(const std::string& path) {
  std::string text;
  ReadBoundedTextFile(path, "a YOLO names file (one class name a line)", kMaxYoloTextFileBytes, &text);
  std::string_view view = text;
  if (view.starts_with("\xEF\xBB\xBF")) view.remove_prefix(3);
  std::vector<std::string> out;
  int first_empty = 0;  // an empty line not yet followed by a name
  ForEachLine(view, [&](int number, std::string_view line) {
    line = Trim(line);
    if (line.empty()) {
      if (first_empty == 0) first_empty = number;
      return;
    }
    if (first_empty != 0) {
      throw InputError(path, LineWhere(first_empty),
                       "empty class name (class " + std::to_string(out.size()) + "); line k names class k - 1");
    }
    if (out.size() >= static_cast<size_t>(kMaxYoloClasses)) {
      throw InputError(path, LineWhere(number), "more than " + std::to_string(kMaxYoloClasses) + " names");
    }
    out.emplace_back(line);
  });
  if (out.empty()) throw InputError(path, "", "holds no class name; expected one name a line");
  return out;
}

}  // namespace

std::vector<std::string> ReadYoloNames(const std::string& path) {
  const std::string ext = Lower(fs::path(path).extension().string());
  std::vector<std::string> names = ext == ".yaml" || ext == ".yml" ? ReadDataYamlNames(path) : ReadClassesText(path);
  // Two classes of one name would merge in every per-class figure.
  std::unordered_map<std::string_view, size_t> first;
  for (size_t k = 0; k < names.size(); ++k) {
    const auto [it, inserted] = first.emplace(names[k], k);
    if (!inserted) {
      throw InputError(path, "", "names: " + Quoted(names[k]) + " names both class " + std::to_string(it->second) +
                                     " and class " + std::to_string(k) + "; expected each name once");
    }
  }
  return names;
}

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
  std::exception_ptr index_error;
  std::thread indexer;
  const auto index_images = [&] {
    try {
      index = IndexImages(images_dir, labels_dir);
    } catch (...) {
      index_error = std::current_exception();
    }
  };
  if (!images_dir_error) {
    try {
      indexer = std::thread(index_images);
    } catch (const std::system_error&) {
      index_images();  // no thread to be had: one after the other
    }
  }
  std::vector<std::pair<std::string, std::string>> files;
  try {
    files = ListTextFiles(labels_dir, "YOLO label files (<stem>.txt)");
  } catch (...) {
    if (indexer.joinable()) indexer.join();
    throw;
  }
  if (indexer.joinable()) indexer.join();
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

std::vector<YoloPrediction> ReadYoloPredictionDirectory(const std::string& dir, std::vector<std::string>* files_read) {
  const auto files = ListTextFiles(dir, "YOLO prediction files (<stem>.txt)");
  if (files_read != nullptr) files_read->clear();
  const RowFormat format{6, "class cx cy w h conf", 0, nullptr};
  struct Buffers {
    std::string text;
  };
  std::vector<std::vector<Row>> rows(files.size());
  ForEachFile<Buffers>(files.size(), [&](size_t i, Buffers& buffers) {
    ReadBoundedTextFile(files[i].second, "a YOLO prediction file", kMaxYoloTextFileBytes, &buffers.text);
    ParseRows(files[i].second, buffers.text, format, &rows[i]);
  });
  size_t total = 0;
  for (const auto& file_rows : rows) total += file_rows.size();
  std::vector<YoloPrediction> out;
  out.reserve(total);
  for (size_t i = 0; i < files.size(); ++i) {
    for (const Row& r : rows[i]) {
      out.push_back(YoloPrediction{files[i].first, r.class_index, r.value[0], r.value[1], r.value[2], r.value[3],
                                   r.value[4], r.line});
    }
    if (files_read != nullptr) files_read->push_back(files[i].second);
  }
  return out;
}

}  // namespace avdet
