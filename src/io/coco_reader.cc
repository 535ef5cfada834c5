#include "avdet/io/coco_reader.h"

#include <algorithm>
#include <unordered_map>
#include <unordered_set>

#include "avdet/core/error.h"

namespace avdet {
namespace {

std::string StripExtension(std::string_view name) {
  const size_t dot = name.rfind('.');
  const size_t slash = name.rfind('/');
  if (dot == std::string_view::npos || (slash != std::string_view::npos && dot < slash)) {
    return std::string(name);
  }
  return std::string(name.substr(0, dot));
}

}  // namespace

Box ReadCocoBox(const JsonInput& input, simdjson::dom::element e, const JsonPath& where) {
  const simdjson::dom::array a = input.Array(e, where);
  if (a.size() != 4) {
    input.Fail(where, "expected [x, y, width, height] (4 numbers), found " +
                          std::to_string(a.size()) + " elements");
  }
  double v[4];
  int i = 0;
  for (simdjson::dom::element x : a) {
    v[i] = input.Number(x, where.Index(i));
    ++i;
  }
  if (v[2] < 0) input.Fail(where.Index(2), "expected a width >= 0, found " + std::to_string(v[2]));
  if (v[3] < 0) input.Fail(where.Index(3), "expected a height >= 0, found " + std::to_string(v[3]));
  return Box{v[0], v[1], v[2], v[3]};
}

GroundTruthSet ReadCocoGroundTruth(const std::string& path, const CocoReadOptions& options) {
  JsonInput input(path);
  const JsonPath root;
  const simdjson::dom::object top = input.Object(input.root(), root);

  GroundTruthSet gt;
  gt.source = GroundTruthSource::kCoco;
  gt.path = path;

  const JsonPath images_path = root.Field("images");
  const simdjson::dom::array images = input.Array(input.Member(top, "images", root), images_path);
  std::unordered_set<int64_t> seen_ids;
  int64_t index = 0;
  for (simdjson::dom::element e : images) {
    const JsonPath where = images_path.Index(index++);
    const simdjson::dom::object o = input.Object(e, where);
    ImageInfo info;
    info.id = input.Integer(input.Member(o, "id", where), where.Field("id"));
    if (!seen_ids.insert(*info.id).second) {
      input.Fail(where.Field("id"), "duplicated image id " + std::to_string(*info.id));
    }
    simdjson::dom::element v;
    if (o["file_name"].get(v) == simdjson::SUCCESS) {
      info.key = StripExtension(input.String(v, where.Field("file_name")));
    } else {
      info.key = std::to_string(*info.id);
    }
    info.scene = SceneOfKey(info.key);
    if (o["width"].get(v) == simdjson::SUCCESS) {
      info.width = static_cast<int>(input.Integer(v, where.Field("width")));
    }
    if (o["height"].get(v) == simdjson::SUCCESS) {
      info.height = static_cast<int>(input.Integer(v, where.Field("height")));
    }
    gt.images.push_back(std::move(info));
  }
  // pycocotools evaluates images in ascending id order.
  std::sort(gt.images.begin(), gt.images.end(),
            [](const ImageInfo& a, const ImageInfo& b) { return *a.id < *b.id; });
  gt.boxes.assign(gt.images.size(), {});
  gt.BuildIndex();

  // Categories that count as vehicles.
  std::unordered_set<int64_t> vehicle_categories;
  simdjson::dom::element categories_element;
  const bool filter = !options.class_names.empty();
  if (filter) {
    const JsonPath categories_path = root.Field("categories");
    if (top["categories"].get(categories_element) != simdjson::SUCCESS) {
      input.Fail(root, "missing field \"categories\", needed to map class names");
    }
    index = 0;
    for (simdjson::dom::element e : input.Array(categories_element, categories_path)) {
      const JsonPath where = categories_path.Index(index++);
      const simdjson::dom::object o = input.Object(e, where);
      const int64_t id = input.Integer(input.Member(o, "id", where), where.Field("id"));
      const std::string_view name = input.String(input.Member(o, "name", where), where.Field("name"));
      if (std::find(options.class_names.begin(), options.class_names.end(), name) !=
          options.class_names.end()) {
        vehicle_categories.insert(id);
      }
    }
  }

  const JsonPath annotations_path = root.Field("annotations");
  const simdjson::dom::array annotations =
      input.Array(input.Member(top, "annotations", root), annotations_path);
  index = 0;
  for (simdjson::dom::element e : annotations) {
    const JsonPath where = annotations_path.Index(index++);
    const simdjson::dom::object o = input.Object(e, where);
    const int64_t image_id =
        input.Integer(input.Member(o, "image_id", where), where.Field("image_id"));
    const auto it = gt.index_by_id.find(image_id);
    if (it == gt.index_by_id.end()) {
      input.Fail(where.Field("image_id"),
                 "image id " + std::to_string(image_id) + " is not listed in \"images\"");
    }
    Detection d;
    d.box = ReadCocoBox(input, input.Member(o, "bbox", where), where.Field("bbox"));
    simdjson::dom::element v;
    if (o["iscrowd"].get(v) == simdjson::SUCCESS) {
      const int64_t crowd = input.Integer(v, where.Field("iscrowd"));
      if (crowd != 0 && crowd != 1) input.Fail(where.Field("iscrowd"), "expected 0 or 1");
      d.crowd = d.ignore = crowd == 1;
    }
    if (filter) {
      const int64_t category =
          input.Integer(input.Member(o, "category_id", where), where.Field("category_id"));
      if (!vehicle_categories.contains(category)) continue;
    }
    gt.boxes[it->second].push_back(d);
  }
  return gt;
}

PredictionSet ReadCocoResults(const std::string& path, const GroundTruthSet& gt,
                              const ResultsReadOptions& options) {
  JsonInput input(path);
  const JsonPath root;
  const simdjson::dom::array results = input.Array(input.root(), root);

  PredictionSet preds;
  preds.path = path;
  preds.boxes.assign(gt.images.size(), {});
  preds.file_order.assign(gt.images.size(), {});

  uint32_t index = 0;
  for (simdjson::dom::element e : results) {
    const JsonPath where = root.Index(index);
    simdjson::dom::object o;
    if (e.get(o) != simdjson::SUCCESS) input.Object(e, where);  // throws

    // One pass over the members: required ones are image_id, bbox, score.
    simdjson::dom::element image_id, bbox, score;
    bool has_image_id = false, has_bbox = false, has_score = false;
    for (const auto field : o) {
      if (field.key == "image_id") {
        image_id = field.value;
        has_image_id = true;
      } else if (field.key == "bbox") {
        bbox = field.value;
        has_bbox = true;
      } else if (field.key == "score") {
        score = field.value;
        has_score = true;
      } else if (field.key == "category_id") {
        input.Integer(field.value, where.Field("category_id"));
      }
    }
    if (!has_image_id) input.Fail(where, "missing required field \"image_id\"");
    if (!has_bbox) input.Fail(where, "missing required field \"bbox\"");
    if (!has_score) input.Fail(where, "missing required field \"score\"");

    size_t image = 0;
    bool found = false;
    std::string unknown;
    int64_t id;
    std::string_view key;
    if (image_id.get(id) == simdjson::SUCCESS) {
      const auto it = gt.index_by_id.find(id);
      found = it != gt.index_by_id.end();
      if (found) image = it->second;
      else unknown = "image id " + std::to_string(id);
    } else if (image_id.get(key) == simdjson::SUCCESS) {
      auto it = gt.index_by_key.find(std::string(key));
      if (it == gt.index_by_key.end()) it = gt.index_by_key.find(StripExtension(key));
      found = it != gt.index_by_key.end();
      if (found) image = it->second;
      else unknown = "image key \"" + std::string(key) + "\"";
    } else {
      input.Fail(where.Field("image_id"),
                 "expected an integer id or a string key, found " +
                     std::string(JsonTypeName(image_id)));
    }

    Detection d;
    d.box = ReadCocoBox(input, bbox, where.Field("bbox"));
    d.score = input.Number(score, where.Field("score"));
    if (!found) {
      if (!options.drop_unknown_images) {
        input.Fail(where.Field("image_id"),
                   unknown + " is not in the ground truth (" + gt.path +
                       "); pass --drop-unknown to drop such predictions");
      }
      ++preds.num_dropped_unknown;
    } else {
      preds.boxes[image].push_back(d);
      preds.file_order[image].push_back(index);
    }
    ++index;
  }
  preds.num_read = index;
  return preds;
}

}  // namespace avdet
