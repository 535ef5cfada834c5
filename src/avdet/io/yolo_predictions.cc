#include "avdet/io/yolo_predictions.h"

#include "avdet/core/error.h"
#include "avdet/io/image_keys.h"
#include "avdet/io/yolo_reader.h"

namespace avdet {

PredictionSet ReadYoloPredictions(const std::string& dir, const GroundTruthSet& gt,
                                  const YoloPredictionReadOptions& options) {
  const std::vector<YoloPrediction> rows = ReadYoloPredictionDirectory(dir);
  const ImageKeyResolver resolver(gt);
  PredictionSet preds;
  preds.path = dir;
  std::vector<Detection> boxes;
  std::vector<uint32_t> image_of, file_position;
  boxes.reserve(rows.size());
  image_of.reserve(rows.size());
  CategoryLabels labels(options.categories);
  std::string stem;
  std::optional<size_t> image;
  bool dropped_any = false;
  for (size_t k = 0; k < rows.size(); ++k) {
    const YoloPrediction& row = rows[k];
    const std::string file = dir + "/" + row.stem + ".txt";
    ++preds.num_read;
    if (k == 0 || row.stem != stem) {
      stem = row.stem;
      image = resolver.ByKey(stem, file, "");
      if (image) {
        const ImageInfo& info = gt.images()[*image];
        if (info.width <= 0 || info.height <= 0) {
          throw InputError(file, "", "the ground truth (" + gt.path + ") gives no width and height for image \"" +
                                         PrintableText(info.key) +
                                         "\", which normalised YOLO coordinates need");
        }
      } else if (!options.drop_unknown_images) {
        throw InputError(file, "", "no ground-truth image has the key \"" + PrintableText(stem) + "\" (" + gt.path +
                                       "); pass --drop-unknown to drop such predictions");
      }
    }
    const std::optional<int32_t> label = labels.ForId(row.class_index);
    if (!label) {
      throw InputError(file, "line " + std::to_string(row.line),
                       "class " + std::to_string(row.class_index) + " is not among " +
                           options.categories->description + " (ids: " + options.categories->ListIds() + ")");
    }
    if (!image) {
      ++preds.num_dropped_unknown;
      dropped_any = true;
      continue;
    }
    const ImageInfo& info = gt.images()[*image];
    const double width = info.width, height = info.height;
    Detection d;
    d.box = Box{(row.cx - row.w / 2.0) * width, (row.cy - row.h / 2.0) * height, row.w * width, row.h * height};
    d.score = row.conf;
    d.label = *label;
    boxes.push_back(d);
    image_of.push_back(static_cast<uint32_t>(*image));
    file_position.push_back(static_cast<uint32_t>(k));
  }
  preds.num_category_ids = labels.NumIds();
  preds.class_names = std::move(labels.class_names());
  preds.Assign(gt.NumImages(), boxes, image_of, dropped_any ? std::span<const uint32_t>(file_position)
                                                            : std::span<const uint32_t>());
  return preds;
}

}  // namespace avdet
