#include "avdet/io/yolo_reader.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <optional>
#include <regex>
#include <sstream>
#include <string_view>
#include <system_error>
#include <thread>
#include <unordered_map>
#include <unordered_set>
#include <utility>

#include "avdet/core/error.h"
#include "avdet/io/image_size.h"
#include "avdet/io/input_file.h"
#include "avdet/io/json_text.h"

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

// The whole file at `path` into *text, whose capacity is reused; refuses
// anything over kMaxYoloTextFileBytes. A regular file is read with
// open/fstat/read (the fewest system calls: a dataset is a file per image);
// a FIFO or pipe is read from that descriptor, opened without blocking, up
// to the limit (one nothing writes to is an error at once, never a wait);
// anything else goes through OpenInputFile, which refuses directories and
// other non-regular files with its message.
void ReadTextFile(const std::string& path, const std::string& what, std::string* text) {
  const auto too_large = [&](long long bytes) {
    return InputError(path, "", "holds " + std::to_string(bytes) + " bytes or more; " + what +
                                    " is read up to " + std::to_string(kMaxYoloTextFileBytes) + " bytes");
  };
  const auto read_error = [&] { return InputError(path, "", "cannot read " + what + ": " + std::strerror(errno)); };
  if (const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK); fd >= 0) {
    struct stat st {};
    if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode)) {
      struct Closer {
        int fd;
        ~Closer() { ::close(fd); }
      } closer{fd};
      if (st.st_size > kMaxYoloTextFileBytes) throw too_large(st.st_size);
      text->resize(static_cast<size_t>(st.st_size));
      size_t got = 0;
      while (got < text->size()) {
        const ssize_t n = ::read(fd, text->data() + got, text->size() - got);
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) throw read_error();
        if (n == 0) break;  // shrank meanwhile
        got += static_cast<size_t>(n);
      }
      text->resize(got);
      return;
    }
    if (::fstat(fd, &st) == 0 && S_ISFIFO(st.st_mode)) {
      // Opened without blocking: a FIFO no program writes to reads as
      // empty at once instead of waiting for a writer forever.
      struct Closer {
        int fd;
        ~Closer() { ::close(fd); }
      } closer{fd};
      text->clear();
      char chunk[1 << 16];
      for (;;) {
        const ssize_t n = ::read(fd, chunk, sizeof chunk);
        if (n < 0 && errno == EINTR) continue;
        if (n < 0 && errno == EAGAIN) {  // a writer, not done yet: wait for it
          ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
          continue;
        }
        if (n < 0) throw read_error();
        if (n == 0) break;  // no writer (left)
        text->append(chunk, static_cast<size_t>(n));
        if (static_cast<long long>(text->size()) > kMaxYoloTextFileBytes) {
          throw too_large(static_cast<long long>(text->size()));
        }
      }
      if (text->empty()) throw InputError(path, "", "is a FIFO that nothing was written to; expected " + what);
      return;
    }
    ::close(fd);
  }
  std::ifstream in = OpenInputFile(path, what, /*binary=*/true);
  text->clear();  // a pipe or a device: read up to the limit
  char chunk[1 << 16];
  while (in.read(chunk, sizeof chunk) || in.gcount() > 0) {
    text->append(chunk, static_cast<size_t>(in.gcount()));
    if (static_cast<long long>(text->size()) > kMaxYoloTextFileBytes) {
      throw too_large(static_cast<long long>(text->size()));
    }
  }
  if (in.bad()) throw read_error();
}

// Runs work(i, state) for i in [0, n) on a few threads, each with its own
// `State` (reusable buffers). When some work throws, the exception of the
// smallest failing i is rethrown, as a loop in order would throw it: blocks
// are handed out in order and none past a known failure is started.
template <typename State, typename Work>
void ParallelFor(size_t n, Work&& work) {
  constexpr size_t kBlock = 32;
  const size_t threads = std::min<size_t>({std::max(1u, std::thread::hardware_concurrency()), 8,
                                           (n + 4 * kBlock - 1) / (4 * kBlock)});
  std::atomic<size_t> next{0};
  std::atomic<size_t> first_failure{SIZE_MAX};
  std::vector<std::exception_ptr> errors(std::max<size_t>(threads, 1));
  std::vector<size_t> error_at(errors.size(), SIZE_MAX);
  const auto run = [&](size_t t) {
    State state;
    for (;;) {
      const size_t begin = next.fetch_add(kBlock);
      if (begin >= n || begin > first_failure.load()) return;
      for (size_t i = begin; i < std::min(n, begin + kBlock); ++i) {
        try {
          work(i, state);
        } catch (...) {
          errors[t] = std::current_exception();
          error_at[t] = i;
          size_t seen = first_failure.load();
          while (i < seen && !first_failure.compare_exchange_weak(seen, i)) {
          }
          return;
        }
      }
    }
  };
  std::vector<std::thread> pool;
  for (size_t t = 1; t < threads; ++t) {
    try {
      pool.emplace_back(run, t);
    } catch (const std::system_error&) {
      break;  // no more threads: the ones there share the work
    }
  }
  run(0);
  for (std::thread& thread : pool) thread.join();
  const size_t worst = static_cast<size_t>(std::min_element(error_at.begin(), error_at.end()) - error_at.begin());
  if (errors[worst]) std::rethrow_exception(errors[worst]);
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

std::string MarkWhere(const YAML::Mark& mark, bool with_column) {
  if (mark.is_null() || mark.line < 0) return "";
  std::string where = "line " + std::to_string(mark.line + 1);
  if (with_column && mark.column >= 0) where += ", column " + std::to_string(mark.column + 1);
  return where;
}

// ---- PyYAML's reading of a data.yaml ----
//
// Ultralytics reads data.yaml with PyYAML's yaml.safe_load: YAML 1.1, where
// yaml-cpp parses YAML 1.2. A file is read only where both parse it alike
// and the names are PyYAML's str() of its values; anything else is refused.

// What PyYAML's SafeLoader makes of a plain (unquoted, untagged) scalar: its
// implicit resolvers (bool, int, float, null, timestamp, merge, value), and
// Python's str() of the value.
enum class Yaml11Kind { kStr, kInt, kFloat, kBool, kNull, kDate, kTimestamp, kRefused };

struct Yaml11Value {
  Yaml11Kind kind = Yaml11Kind::kStr;
  std::string text;           // str(value); for kRefused, why
  std::optional<long long> integer;  // a kInt's value, where it fits
};

// Python's repr() of a float: the shortest digits that round-trip, in
// positional notation for exponents -4..15, else d.ddde+XX.
std::string PythonFloatRepr(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x < 0 ? "-inf" : "inf";
  if (x == 0) return std::signbit(x) ? "-0.0" : "0.0";
  char buf[64];
  const auto end = std::to_chars(buf, buf + sizeof buf, std::fabs(x), std::chars_format::scientific).ptr;
  const std::string_view sci(buf, static_cast<size_t>(end - buf));
  const size_t e = sci.find('e');
  std::string digits;
  for (char c : sci.substr(0, e)) {
    if (c != '.') digits.push_back(c);
  }
  int exponent = 0;
  std::from_chars(sci.data() + e + 1 + (sci[e + 1] == '+' ? 1 : 0), sci.data() + sci.size(), exponent);
  const int point = exponent + 1;  // digits[0..point) before the point
  std::string out = x < 0 ? "-" : "";
  if (point <= -4 || point > 16) {
    out += digits.substr(0, 1);
    if (digits.size() > 1) out += "." + digits.substr(1);
    char exp_text[16];
    std::snprintf(exp_text, sizeof exp_text, "e%c%02d", exponent < 0 ? '-' : '+', std::abs(exponent));
    out += exp_text;
  } else if (point <= 0) {
    out += "0." + std::string(static_cast<size_t>(-point), '0') + digits;
  } else if (static_cast<size_t>(point) >= digits.size()) {
    out += digits + std::string(static_cast<size_t>(point) - digits.size(), '0') + ".0";
  } else {
    out += digits.substr(0, static_cast<size_t>(point)) + "." + digits.substr(static_cast<size_t>(point));
  }
  return out;
}

// A date (and time) PyYAML's construct_yaml_timestamp accepts: Python's
// datetime ranges.
bool IsValidYaml11Timestamp(const std::smatch& m) {
  const auto number = [&](int group) { return std::atoi(m[group].str().c_str()); };
  const int year = number(1), month = number(2), day = number(3);
  if (year < 1 || month < 1 || month > 12 || day < 1) return false;
  static constexpr int kDays[] = {31, 29, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  const bool leap = (year % 4 == 0 && year % 100 != 0) || year % 400 == 0;
  if (day > kDays[month - 1] || (month == 2 && day == 29 && !leap)) return false;
  if (!m[4].matched) return true;
  if (number(4) > 23 || number(5) > 59 || number(6) > 59) return false;
  return !m[8].matched || number(8) <= 23;
}

Yaml11Value ResolveYaml11Plain(const std::string& text) {
  static const std::regex kBool("yes|Yes|YES|no|No|NO|true|True|TRUE|false|False|FALSE|on|On|ON|off|Off|OFF");
  static const std::regex kInt(
      "[-+]?0b[0-1_]+|[-+]?0[0-7_]+|[-+]?(?:0|[1-9][0-9_]*)|[-+]?0x[0-9a-fA-F_]+|[-+]?[1-9][0-9_]*(?::[0-5]?[0-9])+");
  static const std::regex kFloat(
      "[-+]?(?:[0-9][0-9_]*)\\.[0-9_]*(?:[eE][-+][0-9]+)?|\\.[0-9_]+(?:[eE][-+][0-9]+)?"
      "|[-+]?[0-9][0-9_]*(?::[0-5]?[0-9])+\\.[0-9_]*|[-+]?\\.(?:inf|Inf|INF)|\\.(?:nan|NaN|NAN)");
  static const std::regex kNull("~|null|Null|NULL|");
  static const std::regex kTimestamp(
      "([0-9]{4})-([0-9]{1,2})-([0-9]{1,2})"
      "(?:(?:[Tt]|[ ]+)([0-9]{1,2}):([0-9]{2}):([0-9]{2})(?:\\.[0-9]*)?(?:[ ]*(?:Z|([-+])([0-9]{1,2})(?::[0-9]{2})?))?)?");
  Yaml11Value value;
  value.text = text;
  // PyYAML's resolvers by first character: anything else is a string.
  if (!text.empty() && std::string_view("yYnNtTfFoO-+0123456789.~<=").find(text[0]) == std::string_view::npos) {
    return value;
  }
  // Only short scalars can be anything but a string; a long one of number
  // characters is refused rather than converted (std::regex recurses).
  if (text.size() > 256) {
    if (text.find_first_not_of("0123456789_:.+-eEbxabcdefABCDEF") == std::string::npos) {
      return {Yaml11Kind::kRefused, "a number too long to convert as PyYAML does", std::nullopt};
    }
    return value;
  }
  if (text == "<<" || text == "=") {
    return {Yaml11Kind::kRefused, "PyYAML's safe_load cannot read a plain " + text + "; quote it", std::nullopt};
  }
  if (std::regex_match(text, kNull)) return {Yaml11Kind::kNull, "None", std::nullopt};
  if (std::regex_match(text, kBool)) {
    const char c = text[0];
    const bool truth = c == 'y' || c == 'Y' || c == 't' || c == 'T' || text == "on" || text == "On" || text == "ON";
    return {Yaml11Kind::kBool, truth ? "True" : "False", std::nullopt};
  }
  std::string bare;  // without underscores and sign, as construct_yaml_int/float
  for (char c : text) {
    if (c != '_') bare.push_back(c);
  }
  const bool negative = !bare.empty() && bare[0] == '-';
  if (!bare.empty() && (bare[0] == '-' || bare[0] == '+')) bare.erase(0, 1);
  if (std::regex_match(text, kInt)) {
    unsigned __int128 magnitude = 0;
    bool fits = true;
    const auto add_digits = [&](std::string_view digits, unsigned base, unsigned __int128* out) {
      if (digits.empty()) return false;
      unsigned __int128 v = 0;
      for (char c : digits) {
        const unsigned d = c >= 'a' ? static_cast<unsigned>(c - 'a' + 10)
                           : c >= 'A' ? static_cast<unsigned>(c - 'A' + 10)
                                      : static_cast<unsigned>(c - '0');
        v = v * base + d;
        if (v > (static_cast<unsigned __int128>(1) << 64)) fits = false;
        if (!fits) return true;
      }
      *out = v;
      return true;
    };
    bool ok = true;
    std::string python;
    if (bare == "0") {
      magnitude = 0;
    } else if (bare.starts_with("0b")) {
      ok = add_digits(std::string_view(bare).substr(2), 2, &magnitude);
    } else if (bare.starts_with("0x")) {
      ok = add_digits(std::string_view(bare).substr(2), 16, &magnitude);
    } else if (bare[0] == '0') {
      ok = add_digits(bare, 8, &magnitude);
    } else if (bare.find(':') != std::string::npos) {
      size_t from = 0;
      while (fits) {
        const size_t to = bare.find(':', from);
        unsigned __int128 part = 0;
        add_digits(std::string_view(bare).substr(from, to == std::string::npos ? std::string::npos : to - from), 10,
                   &part);
        magnitude = magnitude * 60 + part;
        if (magnitude > (static_cast<unsigned __int128>(1) << 64)) fits = false;
        if (to == std::string::npos) break;
        from = to + 1;
      }
    } else {
      python = (negative ? "-" : "") + bare;  // decimal: the digits themselves
      if (bare.size() <= 18) {
        long long v = 0;
        std::from_chars(bare.data(), bare.data() + bare.size(), v);
        value.integer = negative ? -v : v;
      }
      return {Yaml11Kind::kInt, python, value.integer};
    }
    if (!ok) return {Yaml11Kind::kRefused, "PyYAML cannot convert " + text + " to an integer", std::nullopt};
    if (!fits) return {Yaml11Kind::kRefused, "an integer too large to convert as PyYAML does", std::nullopt};
    char digits[48];
    char* p = digits + sizeof digits;
    unsigned __int128 m = magnitude;
    do {
      *--p = static_cast<char>('0' + static_cast<int>(m % 10));
      m /= 10;
    } while (m != 0);
    python = (negative && magnitude != 0 ? "-" : "") + std::string(p, digits + sizeof digits);
    if (magnitude < (static_cast<unsigned __int128>(1) << 62)) {
      value.integer = static_cast<long long>(magnitude) * (negative ? -1 : 1);
    }
    return {Yaml11Kind::kInt, python, value.integer};
  }
  if (std::regex_match(text, kFloat)) {
    std::string lower = bare;
    for (char& c : lower) c = static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
    const auto python_float = [](const std::string& digits, double* out) {
      if (digits.empty()) return false;
      char* end = nullptr;
      *out = std::strtod(digits.c_str(), &end);
      return end == digits.c_str() + digits.size();
    };
    double x = 0;
    if (lower == ".inf") {
      x = HUGE_VAL;
    } else if (lower == ".nan") {
      x = std::nan("");
    } else if (lower.find(':') != std::string::npos) {
      std::vector<std::string> parts;
      size_t from = 0;
      for (;;) {
        const size_t to = lower.find(':', from);
        parts.push_back(lower.substr(from, to == std::string::npos ? std::string::npos : to - from));
        if (to == std::string::npos) break;
        from = to + 1;
      }
      double base = 1;
      for (size_t k = parts.size(); k-- > 0;) {
        double part = 0;
        if (!python_float(parts[k], &part)) {
          return {Yaml11Kind::kRefused, "PyYAML cannot convert " + text + " to a number", std::nullopt};
        }
        x += part * base;
        base *= 60;
      }
    } else if (!python_float(lower, &x)) {
      return {Yaml11Kind::kRefused, "PyYAML cannot convert " + text + " to a number", std::nullopt};
    }
    return {Yaml11Kind::kFloat, PythonFloatRepr(negative ? -x : x), std::nullopt};
  }
  if (std::smatch m; std::regex_match(text, m, kTimestamp)) {
    if (!IsValidYaml11Timestamp(m)) {
      return {Yaml11Kind::kRefused, "PyYAML reads " + text + " as a date and cannot convert it", std::nullopt};
    }
    const bool date_only = !m[4].matched && m[2].length() == 2 && m[3].length() == 2;
    if (!m[4].matched && !date_only) return value;  // 2020-1-1 matches only the long form: a string
    return {date_only ? Yaml11Kind::kDate : Yaml11Kind::kTimestamp, text, std::nullopt};
  }
  return value;
}

// The characters and lines PyYAML reads otherwise than yaml-cpp, or refuses:
// bytes that are not UTF-8; control characters (PyYAML's "unacceptable
// character"), U+FFFE and U+FFFF; the YAML 1.1 line breaks U+0085, U+2028
// and U+2029 (yaml-cpp reads them as text); tabs (PyYAML refuses them as
// indentation and separation, yaml-cpp does not); directives (a line
// starting with %). A carriage return alone becomes a line feed, the line
// break PyYAML reads it as.
// The UTF-8 sequence at text[i]: its length (0 where it is not UTF-8) and
// code point.
int Utf8Sequence(std::string_view text, size_t i, uint32_t* code) {
  const unsigned char c = static_cast<unsigned char>(text[i]);
  if (c < 0x80) {
    *code = c;
    return 1;
  }
  const int length = c >= 0xf0 && c <= 0xf4 ? 4 : c >= 0xe0 && c < 0xf0 ? 3 : c >= 0xc2 && c < 0xe0 ? 2 : 0;
  if (length == 0 || i + static_cast<size_t>(length) > text.size()) return 0;
  uint32_t value = length == 2 ? c & 0x1fu : length == 3 ? c & 0x0fu : c & 0x07u;
  for (int k = 1; k < length; ++k) {
    const unsigned char next = static_cast<unsigned char>(text[i + static_cast<size_t>(k)]);
    if ((next & 0xc0) != 0x80) return 0;
    value = (value << 6) | (next & 0x3fu);
  }
  if ((length == 3 && value < 0x800) || (length == 4 && (value < 0x10000 || value > 0x10ffff)) ||
      (value >= 0xd800 && value <= 0xdfff)) {
    return 0;
  }
  *code = value;
  return length;
}

void CheckYaml11Text(const std::string& path, std::string& text) {
  int line = 1;
  size_t line_start = 0;
  const auto refuse = [&](size_t at, const std::string& what) {
    throw InputError(path, "line " + std::to_string(line) + ", column " + std::to_string(at - line_start + 1), what);
  };
  for (size_t i = 0; i < text.size();) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c == '\r' && (i + 1 >= text.size() || text[i + 1] != '\n')) {
      // A line ending of a carriage return alone, a line break to PyYAML
      // and not always to yaml-cpp: a line feed to both.
      text[i] = '\n';
    }
    if (text[i] == '\n') {
      ++line;
      line_start = ++i;
      continue;
    }
    if (c == '%' && i == line_start) {
      refuse(i, "a YAML directive (%...); a data.yaml is read without directives");
    }
    if (c == '\t') {
      refuse(i, "a tab character; PyYAML (Ultralytics) refuses tabs in indentation and between tokens, so a data.yaml "
                "is read without them (indent with spaces; write \\t inside double quotes)");
    }
    if (c < 0x80) {
      if ((c < 0x20 && c != '\r') || c == 0x7f) {
        refuse(i, "a control character (byte " + std::to_string(c) + "); PyYAML refuses it");
      }
      ++i;
      continue;
    }
    uint32_t code = 0;
    const int length = Utf8Sequence(text, i, &code);
    if (length == 0) refuse(i, "a byte that is not UTF-8; PyYAML (Ultralytics) reads data.yaml as UTF-8");
    if (code == 0x85 || code == 0x2028 || code == 0x2029) {
      refuse(i, "a YAML 1.1 line break (U+0085, U+2028 or U+2029) that yaml-cpp would read as text; "
                "write it as an escape inside double quotes");
    }
    if ((code >= 0x80 && code < 0xa0) || code == 0xfffe || code == 0xffff) {
      refuse(i, "a control character (U+" + std::to_string(code) + "); PyYAML refuses it");
    }
    i += static_cast<size_t>(length);
  }
}

// Every node of the document as PyYAML's safe_load would build it: no tag
// but !!str, !!seq and !!map (and the non-specific !), no collection as a
// mapping key (unhashable in Python), no plain scalar PyYAML cannot
// construct (an invalid date, << or =). Aliases are followed, to a budget.
// Where a scalar's text starts: past its tag and anchor (yaml-cpp's mark
// is at the first of them).
size_t ScalarContentStart(std::string_view text, const YAML::Mark& mark) {
  size_t at = mark.pos >= 0 ? static_cast<size_t>(mark.pos) : text.size();
  while (at < text.size() && (text[at] == '!' || text[at] == '&')) {
    at = std::min(text.find_first_of(" \r\n", at), text.size());
    at = std::min(text.find_first_not_of(" \r\n", at), text.size());
  }
  return at;
}

// Whether a node's properties (its tag and anchor) hold the non-specific
// tag `!`.
bool HasNonSpecificTag(std::string_view text, const YAML::Mark& mark) {
  size_t at = mark.pos >= 0 ? static_cast<size_t>(mark.pos) : text.size();
  while (at < text.size() && (text[at] == '!' || text[at] == '&')) {
    const size_t end = std::min(text.find_first_of(" \r\n", at), text.size());
    if (end == at + 1 && text[at] == '!') return true;
    at = std::min(text.find_first_not_of(" \r\n", end), text.size());
  }
  return false;
}

// A tag of a node's properties with a character PyYAML's tags cannot hold,
// or a flow indicator (, [ ]) that they can: yaml-cpp ends a tag at either
// and reads on (`!"x` is ! and a quoted "x, `[!,x]` is ! and x).
bool HasUnreadableTag(std::string_view text, const YAML::Mark& mark) {
  static constexpr std::string_view kTagCharacters =
      "0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz-;/?:@&=+$_.!~*'()%";
  size_t at = mark.pos >= 0 ? static_cast<size_t>(mark.pos) : text.size();
  while (at < text.size() && (text[at] == '!' || text[at] == '&')) {
    const size_t end = std::min(text.find_first_of(" \r\n", at), text.size());
    if (text[at] == '!') {
      std::string_view tag = text.substr(at, end - at);
      if (tag.starts_with("!<") && tag.ends_with(">")) {  // verbatim: read to the > by both
        for (char c : tag.substr(2, tag.size() - 3)) {
          if (kTagCharacters.find(c) == std::string_view::npos && c != ',' && c != '[' && c != ']') return true;
        }
      } else if (tag.find_first_not_of(kTagCharacters) != std::string_view::npos) {
        return true;
      }
    }
    at = std::min(text.find_first_not_of(" \r\n", end), text.size());
  }
  return false;
}

// Whether the quoted scalar opening at text[at] closes: yaml-cpp ends one
// that never closes at the end of the file, PyYAML refuses it.
bool QuotedScalarCloses(std::string_view text, size_t at) {
  const char quote = text[at];
  for (size_t i = at + 1; i < text.size(); ++i) {
    if (quote == '"' && text[i] == '\\') {
      ++i;  // an escaped character
    } else if (text[i] == quote) {
      if (quote == '\'' && i + 1 < text.size() && text[i + 1] == '\'') {
        ++i;  // '' inside single quotes
      } else {
        return true;
      }
    }
  }
  return false;
}

// The parser's events, where they differ from PyYAML's: one document
// only; anchor names of letters, digits, - and _ (yaml-cpp takes more),
// each given once.
class Yaml11AnchorCheck : public YAML::EventHandler {
 public:
  explicit Yaml11AnchorCheck(const std::string& path) : path_(path) {}
  void OnDocumentStart(const YAML::Mark& mark) override {
    if (++documents_ > 1) {
      throw InputError(path_, MarkWhere(mark, false),
                       "a second YAML document (or a line yaml-cpp reads as one); PyYAML reads a data.yaml of one "
                       "document");
    }
    seen_.clear();  // anchors are per document
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
  void OnAnchor(const YAML::Mark& mark, const std::string& name) override {
    const bool ok = !name.empty() && std::all_of(name.begin(), name.end(), [](char c) {
      return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '-' || c == '_';
    });
    if (!ok) {
      throw InputError(path_, MarkWhere(mark, true),
                       "the anchor " + Quoted(name) + "; PyYAML reads anchors of letters, digits, - and _ only");
    }
    if (!seen_.insert(name).second) {
      throw InputError(path_, MarkWhere(mark, true),
                       "the anchor " + Quoted(name) + " is given twice; PyYAML refuses a repeated anchor");
    }
  }

 private:
  const std::string& path_;
  std::unordered_set<std::string> seen_;
  int documents_ = 0;
};

void CheckYaml11Nodes(const std::string& path, const std::string& text, const YAML::Node& root) {
  constexpr size_t kMaxVisits = 1'000'000;
  std::vector<std::pair<YAML::Node, bool>> stack{{root, false}};  // (node, inside a flow collection)
  size_t visits = 0;
  while (!stack.empty()) {
    const YAML::Node node = stack.back().first;
    const bool in_flow = stack.back().second;
    stack.pop_back();
    if (++visits > kMaxVisits) {
      throw InputError(path, "", "more than " + std::to_string(kMaxVisits) + " YAML nodes (through aliases)");
    }
    const std::string& tag = node.Tag();
    const auto refuse_tag = [&] {
      throw InputError(path, MarkWhere(node.Mark(), true),
                       "the tag " + Quoted(tag) + "; a data.yaml is read with no tag but !!str, !!seq and !!map");
    };
    switch (node.Type()) {
      case YAML::NodeType::Scalar:
        if (HasUnreadableTag(text, node.Mark())) {
          throw InputError(path, MarkWhere(node.Mark(), true), "a tag with a character that yaml-cpp and PyYAML read differently (a quote, a comma, a bracket)");
        }
        if (const size_t at = ScalarContentStart(text, node.Mark());
            at < text.size() && (text[at] == '|' || text[at] == '>') && tag != "?") {
          // A block scalar's header: indicators, then a space or the line end.
          const size_t after = std::min(text.find_first_not_of("+-0123456789", at + 1), text.size());
          if (after < text.size() && text[after] != ' ' && text[after] != '\n' && text[after] != '\r') {
            throw InputError(path, MarkWhere(node.Mark(), true),
                             "a block scalar header (| or >) not followed by a space or the line end");
          }
        }
        if (tag == "!" && HasNonSpecificTag(text, node.Mark())) {
          // PyYAML resolves `! x` (quoted too) as if plain, YAML as a string.
          throw InputError(path, MarkWhere(node.Mark(), true),
                           "the non-specific tag !, which PyYAML and yaml-cpp read differently");
        }
        if (const size_t at = ScalarContentStart(text, node.Mark());
            tag != "?" && at < text.size() && (text[at] == '"' || text[at] == '\'') && !QuotedScalarCloses(text, at)) {
          throw InputError(path, MarkWhere(node.Mark(), true),
                           "a quoted name or value is never closed (no " + std::string(1, text[at]) +
                               " before the end)");
        }
        if (const size_t at = ScalarContentStart(text, node.Mark());
            tag == "?" && in_flow && at < text.size() && (text[at] == ':' || text[at] == '?')) {
          // PyYAML starts no plain scalar with : or ? inside [] or {}.
          throw InputError(path, MarkWhere(node.Mark(), true),
                           "a plain " + std::string(1, text[at]) + "... inside [] or {} (PyYAML refuses it; quote it)");
        }
        if (tag == "?") {
          const Yaml11Value value = ResolveYaml11Plain(node.Scalar());
          if (value.kind == Yaml11Kind::kRefused) throw InputError(path, MarkWhere(node.Mark(), true), value.text);
        } else if (tag != "!" && tag != "tag:yaml.org,2002:str") {
          refuse_tag();
        }
        break;
      case YAML::NodeType::Sequence:
        if (tag != "?" && tag != "tag:yaml.org,2002:seq") refuse_tag();
        for (const auto& item : node) {
          if (node.Style() == YAML::EmitterStyle::Flow && item.IsNull()) {
            // `[a, , b]`: an empty entry, which PyYAML refuses (`~` is null).
            const size_t at = ScalarContentStart(text, item.Mark());
            if (at >= text.size() || text[at] == ',' || text[at] == ']') {
              throw InputError(path, MarkWhere(item.Mark(), true), "an empty entry in a [] list (PyYAML refuses it)");
            }
          }
          stack.emplace_back(item, in_flow || node.Style() == YAML::EmitterStyle::Flow);
        }
        break;
      case YAML::NodeType::Map:
        if (tag != "?" && tag != "tag:yaml.org,2002:map") refuse_tag();
        for (const auto& entry : node) {
          const YAML::Mark key = entry.first.Mark();
          const YAML::Mark value = entry.second.Mark();
          if (entry.first.IsSequence() || entry.first.IsMap()) {
            throw InputError(path, MarkWhere(key, true), "a list or a map as a key (PyYAML cannot read it)");
          }
          if (entry.first.IsNull()) {
            throw InputError(path, MarkWhere(key, true), "an empty key (PyYAML refuses it in most places)");
          }
          // An explicit key (`? names`): on the line of its ?.
          bool explicit_key = false;
          for (size_t at = key.pos > 0 ? static_cast<size_t>(key.pos) : 0, newline = 0; at-- > 0;) {
            if (text[at] == ' ') continue;
            if (text[at] == '\n' || text[at] == '\r') {
              ++newline;
              continue;
            }
            explicit_key = text[at] == '?';
            if (explicit_key && newline > 0) {
              throw InputError(path, MarkWhere(key, true), "an explicit key (?) that starts on a later line than its ?");
            }
            break;
          }
          // In a block mapping a value on a later line is indented past its
          // key (a block list may start at the key's column): PyYAML
          // refuses the rest, yaml-cpp not always.
          if (node.Style() == YAML::EmitterStyle::Block && !explicit_key && !entry.second.IsNull() &&
              value.line > key.line &&
              value.column <= key.column &&
              !(entry.second.IsSequence() && entry.second.Style() == YAML::EmitterStyle::Block &&
                value.column == key.column)) {
            throw InputError(path, MarkWhere(value, true),
                             "the value of " + Quoted(entry.first.Scalar()) + " is not indented past its key");
          }
          if (entry.second.IsNull() && value.pos == key.pos) {
            // yaml-cpp reads `nc 1` in a block mapping as a key with no
            // value; PyYAML refuses it.
            throw InputError(path, MarkWhere(key, true), Quoted(entry.first.Scalar()) + " is a key without ':'");
          }
          stack.emplace_back(entry.first, in_flow || node.Style() == YAML::EmitterStyle::Flow);
          stack.emplace_back(entry.second, in_flow || node.Style() == YAML::EmitterStyle::Flow);
        }
        break;
      default:
        if (!tag.empty() && tag != "?") refuse_tag();
        break;
    }
  }
}

std::vector<std::string> ReadYamlNames(const std::string& path) {
  std::string text;
  ReadTextFile(path, "an Ultralytics data.yaml", &text);
  // A byte-order mark (which PyYAML skips) off, so that yaml-cpp's marks
  // are offsets into `text`.
  if (text.starts_with("\xEF\xBB\xBF")) text.erase(0, 3);
  CheckYaml11Text(path, text);
  YAML::Node root;
  try {
    // The events first: anchors, and one document only (PyYAML refuses a
    // second; yaml-cpp's LoadAll never ends on some inputs, such as a
    // leading comma, which start document after document).
    std::istringstream stream(text);
    YAML::Parser parser(stream);
    Yaml11AnchorCheck events(path);
    while (parser.HandleNextDocument(events)) {
    }
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(path, MarkWhere(e.mark, true), "malformed YAML: " + e.msg);
  }
  CheckYaml11Nodes(path, text, root);
  if (!root.IsMap()) throw InputError(path, MarkWhere(root.Mark(), false), "expected a YAML mapping holding names:");
  // A key twice: yaml-cpp would take the first, PyYAML (Ultralytics) the
  // last; refused rather than read unlike Ultralytics.
  std::vector<std::pair<std::string, int>> keys;
  for (const auto& entry : root) {
    if (!entry.first.IsScalar()) continue;
    const std::string& key = entry.first.Scalar();
    for (const auto& [seen, line] : keys) {
      if (seen == key) {
        throw InputError(path, MarkWhere(entry.first.Mark(), false),
                         "the key " + Quoted(key) + " appears twice (first on line " + std::to_string(line) +
                             "); PyYAML would take the last, so give it once");
      }
    }
    keys.emplace_back(key, entry.first.Mark().line + 1);
  }
  const YAML::Node names = root["names"];
  if (!names) throw InputError(path, "", "no names: entry; expected names: as a list or a map {index: name}");
  const std::string names_where = MarkWhere(names.Mark(), false);
  // A name: any scalar, as Ultralytics takes str(v). yaml-cpp ends a quoted
  // scalar that is never closed at the end of the file (PyYAML refuses it),
  // so a quoted name's closing quote is looked for here.
  const auto name_of = [&](const YAML::Node& node, const std::string& what) {
    if (node.IsNull()) {
      throw InputError(path, MarkWhere(node.Mark(), false),
                       what + " is empty (PyYAML would read the name None); expected a name");
    }
    if (!node.IsScalar()) {
      throw InputError(path, MarkWhere(node.Mark(), false), what + " must be a name (a YAML scalar)");
    }
    const size_t at = ScalarContentStart(text, node.Mark());
    if (at < text.size() && (text[at] == '|' || text[at] == '>')) {
      const size_t header_end = std::min(text.find_first_of(" #\r\n", at), text.size());
      if (text.find_first_of("+123456789", at) < header_end) {
        throw InputError(path, MarkWhere(node.Mark(), true),
                         what + ": a block scalar with a keep (+) or indentation (1-9) indicator, which yaml-cpp "
                                "and PyYAML read differently; write the name on its line, quoted where needed");
      }
    }
    if (node.Scalar().find('\0') != std::string::npos) {
      throw InputError(path, MarkWhere(node.Mark(), false), what + ": a name cannot hold a NUL character");
    }
    if (!IsUtf8(node.Scalar())) {
      // yaml-cpp writes the escapes \N and \_ as single bytes.
      throw InputError(path, MarkWhere(node.Mark(), true),
                       what + ": an escape yaml-cpp does not decode to UTF-8 (\\N, \\_); write the character itself");
    }
    if (node.Tag() != "?") return node.Scalar();  // quoted or !!str: a string as written
    // Plain: str() of what PyYAML makes of it (1.50 is "1.5", yes "True").
    Yaml11Value value = ResolveYaml11Plain(node.Scalar());
    if (value.kind == Yaml11Kind::kNull) {
      throw InputError(path, MarkWhere(node.Mark(), false),
                       what + " is empty (PyYAML would read the name None); expected a name");
    }
    if (value.kind == Yaml11Kind::kTimestamp) {
      throw InputError(path, MarkWhere(node.Mark(), false),
                       what + ": PyYAML reads " + Quoted(node.Scalar()) +
                           " as a date and time, which it writes otherwise; quote the name");
    }
    return std::move(value.text);
  };
  std::vector<std::string> out;
  if (names.IsSequence()) {
    for (size_t k = 0; k < names.size(); ++k) {
      if (k >= static_cast<size_t>(kMaxYoloClasses)) {
        throw InputError(path, names_where, "more than " + std::to_string(kMaxYoloClasses) + " names");
      }
      out.push_back(name_of(names[k], "names[" + std::to_string(k) + "]"));
    }
  } else if (names.IsMap()) {
    std::vector<std::optional<std::string>> by_index;
    std::vector<int> lines;  // of each index, for a duplicate
    for (const auto& entry : names) {
      const YAML::Node& key = entry.first;
      const std::string where = MarkWhere(key.Mark(), false);
      const std::string key_text = key.IsScalar() ? key.Scalar() : std::string();
      // The index PyYAML's int() gives: a plain integer as YAML 1.1 reads
      // it (010 is 8, 0x1f is 31); a quoted one of decimal digits.
      long long index = -1;
      if (key.IsScalar() && key.Tag() == "?") {
        const Yaml11Value value = ResolveYaml11Plain(key_text);
        if (value.kind == Yaml11Kind::kInt && value.integer) index = *value.integer;
      } else if (key.IsScalar() && !key_text.empty() && key_text.size() <= 9 &&
                 std::all_of(key_text.begin(), key_text.end(), [](char c) { return c >= '0' && c <= '9'; })) {
        std::from_chars(key_text.data(), key_text.data() + key_text.size(), index);
      }
      if (index < 0 || index >= kMaxYoloClasses) {
        throw InputError(path, where,
                         "names: a map's keys must be class indices 0.." + std::to_string(kMaxYoloClasses - 1) +
                             ", found " + Quoted(key_text));
      }
      if (static_cast<size_t>(index) >= by_index.size()) {
        by_index.resize(static_cast<size_t>(index) + 1);
        lines.resize(static_cast<size_t>(index) + 1, 0);
      }
      if (by_index[static_cast<size_t>(index)]) {
        throw InputError(path, where,
                         "names: index " + std::to_string(index) + " appears twice (first on line " +
                             std::to_string(lines[static_cast<size_t>(index)]) + ")");
      }
      by_index[static_cast<size_t>(index)] = name_of(entry.second, "names[" + std::to_string(index) + "]");
      lines[static_cast<size_t>(index)] = key.Mark().line + 1;
    }
    std::string missing;
    size_t num_missing = 0;
    for (size_t k = 0; k < by_index.size(); ++k) {
      if (by_index[k]) continue;
      if (++num_missing <= 10) missing += (missing.empty() ? "" : ", ") + std::to_string(k);
    }
    if (num_missing > 0) {
      if (num_missing > 10) missing += " and " + std::to_string(num_missing - 10) + " more";
      throw InputError(path, names_where,
                       "names: a map must hold every index 0.." + std::to_string(by_index.size() - 1) +
                           " without gaps; missing " + missing);
    }
    for (auto& name : by_index) out.push_back(std::move(*name));
  } else {
    throw InputError(path, names_where, "names: must be a list or a map {index: name}");
  }
  if (out.empty()) throw InputError(path, names_where, "names: holds no name");
  if (const YAML::Node nc = root["nc"]) {
    // As Ultralytics compares it: the integer PyYAML reads (a plain one).
    const std::string nc_text = nc.IsScalar() ? nc.Scalar() : std::string();
    std::optional<long long> count;
    if (nc.IsScalar() && nc.Tag() == "?") {
      const Yaml11Value value = ResolveYaml11Plain(nc_text);
      if (value.kind == Yaml11Kind::kInt) count = value.integer;
    }
    if (count != static_cast<long long>(out.size())) {
      throw InputError(path, MarkWhere(nc.Mark(), false),
                       "nc: " + Quoted(nc_text) + " does not match the " + std::to_string(out.size()) +
                           " names");
    }
  }
  return out;
}

std::vector<std::string> ReadClassesText(const std::string& path) {
  std::string text;
  ReadTextFile(path, "a YOLO names file (one class name a line)", &text);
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
  std::vector<std::string> names = ext == ".yaml" || ext == ".yml" ? ReadYamlNames(path) : ReadClassesText(path);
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
  ParallelFor<Buffers>(files.size(), [&](size_t i, Buffers& buffers) {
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
      ReadTextFile(label_path, "a YOLO label file", &buffers.text);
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
  ParallelFor<Buffers>(files.size(), [&](size_t i, Buffers& buffers) {
    ReadTextFile(files[i].second, "a YOLO prediction file", &buffers.text);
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
