#include <filesystem>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "avdet/core/error.h"
#include "avdet/io/data_yaml.h"
#include "avdet/io/text_file.h"
#include "avdet/io/yolo_reader.h"
#include "avdet/io/yolo_text.h"

namespace avdet {

using namespace yolo_text;  // NOLINT: the YOLO readers' shared helpers

namespace {

namespace fs = std::filesystem;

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
      throw InputError(path, "", "names: " + YoloQuoted(names[k]) + " names both class " + std::to_string(it->second) +
                                     " and class " + std::to_string(k) + "; expected each name once");
    }
  }
  return names;
}

}  // namespace avdet
