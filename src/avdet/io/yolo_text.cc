#include "avdet/io/yolo_text.h"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <system_error>

#include "avdet/core/error.h"
#include "avdet/io/yolo_reader.h"

namespace avdet::yolo_text {

namespace fs = std::filesystem;

namespace {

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
                         ", found " + YoloQuoted(field));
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
                     std::string(kValueNames[k]) + " must be a number, found " + YoloQuoted(field));
  }
  if (!std::isfinite(value)) {
    throw InputError(path, LineWhere(line),
                     std::string(kValueNames[k]) + " must be finite, found " + YoloQuoted(field));
  }
  if ((k == 2 || k == 3) && value < 0) {
    throw InputError(path, LineWhere(line),
                     std::string(kValueNames[k]) + " must not be negative, found " + YoloQuoted(field));
  }
  if (value < -kSlack || value > 1 + kSlack) {
    throw InputError(path, LineWhere(line),
                     std::string(kValueNames[k]) + " must lie in [0, 1] (" + kValueMeanings[k] + "), found " +
                         YoloQuoted(field));
  }
  return value;
}

// Appends the rows of `text` (the file at `path`) to *rows.
}  // namespace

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
                       what + ", found " + std::to_string(count) + ": " + YoloQuoted(Trim(line), 80));
    }
    Row row;
    row.line = number;
    row.class_index = ParseClass(path, number, fields[0], format);
    for (size_t k = 1; k < count; ++k) row.value[k - 1] = ParseValue(path, number, fields[k], static_cast<int>(k - 1));
    rows->push_back(row);
  });
}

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

}  // namespace avdet::yolo_text
