#include <string>
#include <vector>

#include "avdet/io/text_file.h"
#include "avdet/io/yolo_reader.h"
#include "avdet/io/yolo_text.h"

namespace avdet {

using namespace yolo_text;  // NOLINT: the YOLO readers' shared helpers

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
