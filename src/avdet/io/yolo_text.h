// What the YOLO text readers share (yolo_reader.cc: labels, yolo_names.cc:
// names, yolo_prediction_files.cc: prediction files): the rows
// "class cx cy w h [conf]", the directory listing, lines, and the threads
// files are read on. Internal to io/.
#pragma once

#include <algorithm>
#include <string>
#include <string_view>
#include <thread>
#include <utility>
#include <vector>

#include "avdet/core/error.h"
#include "avdet/core/parallel.h"

namespace avdet::yolo_text {

// How far past [0, 1] a normalised number may lie (rounding in the writer).
inline constexpr double kSlack = 1e-9;
inline constexpr std::string_view kSpace = " \t\r\v\f";

inline std::string Lower(std::string text) {
  for (char& c : text) c = static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
  return text;
}

inline std::string_view Trim(std::string_view text) {
  const size_t first = text.find_first_not_of(kSpace);
  if (first == std::string_view::npos) return {};
  return text.substr(first, text.find_last_not_of(kSpace) - first + 1);
}

inline std::string YoloQuoted(std::string_view text, size_t limit = 60) {
  std::string out = "\"" + PrintableText(text.substr(0, limit));
  return out + (text.size() > limit ? "...\"" : "\"");
}

inline std::string LineWhere(int line) { return "line " + std::to_string(line); }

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

// The rows of one file's `text` (its path for messages) into *rows;
// throws InputError naming the file and line.
void ParseRows(const std::string& path, std::string_view text, const RowFormat& format, std::vector<Row>* rows);

// The `<stem>.txt` files of `dir` (not recursive, classes.txt left out),
// sorted by stem: (stem, path).
std::vector<std::pair<std::string, std::string>> ListTextFiles(const std::string& dir, const std::string& what);

}  // namespace avdet::yolo_text
