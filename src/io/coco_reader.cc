#include "avdet/io/coco_reader.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <unordered_map>
#include <unordered_set>

#include "avdet/core/error.h"

namespace avdet {
namespace {

namespace od = simdjson::ondemand;

// An image's width or height: whole pixels, 0 (unknown) to kMaxImageSide.
int ImageDimension(JsonInput& input, od::value v, const JsonPath& where) {
  const int64_t value = input.Integer(v, where);
  if (value < 0 || value > kMaxImageSide) {
    input.Fail(where, "expected a size in pixels from 0 to " + std::to_string(kMaxImageSide) + ", found " +
                          std::to_string(value));
  }
  return static_cast<int>(value);
}

std::string StripExtension(std::string_view name) {
  const size_t dot = name.rfind('.');
  const size_t slash = name.rfind('/');
  if (dot == std::string_view::npos || (slash != std::string_view::npos && dot < slash)) {
    return std::string(name);
  }
  return std::string(name.substr(0, dot));
}

// Calls visit(key, value, path) for every member of `object`.
template <typename Visit>
void ForEachMember(JsonInput& input, od::object object, const JsonPath& where, Visit&& visit) {
  for (auto member : object) {
    od::field field;
    if (const auto error = std::move(member).get(field)) input.Fail(error, where, "an object member");
    // The raw key, compared as written: readers only look for plain ASCII
    // names, and keys written with escapes are skipped like unknown ones.
    const char* raw = field.key().raw();
    size_t length = 0;
    while (raw[length] != '"') length += raw[length] == '\\' ? 2 : 1;
    const std::string_view key(raw, length);
    visit(key, field.value(), where.Field(key));
  }
}

// The number of elements of `array`, which can then still be iterated.
size_t CountElements(JsonInput& input, od::array& array, const JsonPath& where) {
  size_t count = 0;
  if (const auto error = array.count_elements().get(count)) input.Fail(error, where, "an array");
  return count;
}

// Calls visit(value, path) for every element of `array`.
template <typename Visit>
void ForEachElement(JsonInput& input, od::array array, const JsonPath& where, Visit&& visit) {
  int64_t index = 0;
  for (auto element : array) {
    od::value value;
    const JsonPath at = where.Index(index++);
    if (const auto error = std::move(element).get(value)) input.Fail(error, at, "a value");
    visit(value, at);
  }
}

struct RawAnnotation {
  int64_t image_id;
  int64_t category_id;  // -1 when absent
  Detection detection;
};

}  // namespace

Box ReadCocoBox(JsonInput& input, od::value value, const JsonPath& where) {
  double v[4];
  int n = 0;
  ForEachElement(input, input.Array(value, where), where, [&](od::value x, const JsonPath& at) {
    if (n == 4) input.Fail(where, "expected [x, y, width, height], found more than 4 elements");
    v[n++] = input.Number(x, at);
  });
  if (n != 4) {
    input.Fail(where, "expected [x, y, width, height] (4 numbers), found " + std::to_string(n) +
                          " element(s)");
  }
  if (v[2] < 0) input.Fail(where.Index(2), "expected a width >= 0, found " + std::to_string(v[2]));
  if (v[3] < 0) input.Fail(where.Index(3), "expected a height >= 0, found " + std::to_string(v[3]));
  for (int i = 0; i < 4; ++i) {
    if (std::fabs(v[i]) > kMaxCoordinate) {
      char found[32];
      std::snprintf(found, sizeof found, "%g", v[i]);
      input.Fail(where.Index(i), std::string("expected a coordinate within +-1e9 pixels, found ") + found);
    }
  }
  return Box{v[0], v[1], v[2], v[3]};
}

GroundTruthSet ReadCocoGroundTruth(const std::string& path, const CocoReadOptions& options) {
  JsonInput input(path);
  const JsonPath root;
  std::vector<ImageInfo> images;
  std::vector<RawAnnotation> annotations;
  std::unordered_map<int64_t, std::string> category_names;
  bool has_images = false, has_annotations = false, has_categories = false;

  ForEachMember(input, input.RootObject(), root, [&](std::string_view key, od::value value,
                                                     const JsonPath& at) {
    if (key == "images") {
      has_images = true;
      od::array array = input.Array(value, at);
      images.reserve(CountElements(input, array, at));
      ForEachElement(input, array, at, [&](od::value e, const JsonPath& where) {
        ImageInfo info;
        bool has_id = false;
        ForEachMember(input, input.Object(e, where), where,
                      [&](std::string_view k, od::value v, const JsonPath& w) {
                        if (k == "id") {
                          info.id = input.Integer(v, w);
                          has_id = true;
                        } else if (k == "file_name") {
                          info.key = StripExtension(input.String(v, w));
                        } else if (k == "width") {
                          info.width = ImageDimension(input, v, w);
                        } else if (k == "height") {
                          info.height = ImageDimension(input, v, w);
                        }
                      });
        if (!has_id) input.Fail(where, "missing required field \"id\"");
        if (info.key.empty()) info.key = std::to_string(*info.id);
        info.scene = SceneOfKey(info.key);
        images.push_back(std::move(info));
      });
    } else if (key == "annotations") {
      has_annotations = true;
      od::array array = input.Array(value, at);
      annotations.reserve(CountElements(input, array, at));
      ForEachElement(input, array, at, [&](od::value e, const JsonPath& where) {
        RawAnnotation a{0, -1, {}};
        bool has_image_id = false, has_bbox = false;
        ForEachMember(input, input.Object(e, where), where,
                      [&](std::string_view k, od::value v, const JsonPath& w) {
                        if (k == "image_id") {
                          a.image_id = input.Integer(v, w);
                          has_image_id = true;
                        } else if (k == "bbox") {
                          a.detection.box = ReadCocoBox(input, v, w);
                          has_bbox = true;
                        } else if (k == "iscrowd") {
                          const int64_t crowd = input.Integer(v, w);
                          if (crowd != 0 && crowd != 1) input.Fail(w, "expected 0 or 1");
                          a.detection.crowd = a.detection.ignore = crowd == 1;
                        } else if (k == "category_id") {
                          a.category_id = input.Integer(v, w);
                        }
                      });
        if (!has_image_id) input.Fail(where, "missing required field \"image_id\"");
        if (!has_bbox) input.Fail(where, "missing required field \"bbox\"");
        annotations.push_back(a);
      });
    } else if (key == "categories") {
      has_categories = true;
      ForEachElement(input, input.Array(value, at), at, [&](od::value e, const JsonPath& where) {
        std::optional<int64_t> id;
        std::string name;
        ForEachMember(input, input.Object(e, where), where,
                      [&](std::string_view k, od::value v, const JsonPath& w) {
                        if (k == "id") id = input.Integer(v, w);
                        if (k == "name") name = input.String(v, w);
                      });
        if (!id) input.Fail(where, "missing required field \"id\"");
        category_names[*id] = name;
      });
    }
  });
  input.ExpectEnd();
  if (!has_images) input.Fail(root, "missing required field \"images\"");
  if (!has_annotations) input.Fail(root, "missing required field \"annotations\"");

  // pycocotools evaluates images in ascending id order.
  std::vector<size_t> order(images.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return *images[a].id < *images[b].id; });
  for (size_t k = 1; k < order.size(); ++k) {
    if (*images[order[k]].id == *images[order[k - 1]].id) {
      const JsonPath images_path = root.Field("images");
      input.Fail(images_path.Index(static_cast<int64_t>(std::max(order[k], order[k - 1]))).Field("id"),
                 "duplicated image id " + std::to_string(*images[order[k]].id));
    }
  }
  std::vector<ImageInfo> sorted;
  sorted.reserve(images.size());
  for (size_t i : order) sorted.push_back(std::move(images[i]));

  std::unordered_set<int64_t> vehicle_categories;
  const bool filter = !options.class_names.empty();
  if (filter) {
    if (!has_categories) input.Fail(root, "missing field \"categories\", needed to map class names");
    for (const auto& [id, name] : category_names) {
      if (std::find(options.class_names.begin(), options.class_names.end(), name) !=
          options.class_names.end()) {
        vehicle_categories.insert(id);
      }
    }
  }

  GroundTruthSet gt;
  gt.source = GroundTruthSource::kCoco;
  gt.path = path;
  gt.Assign(std::move(sorted), {}, std::vector<uint32_t>(order.size() + 1, 0));
  // Group annotations by image, keeping file order within each image.
  std::vector<uint32_t> image_of;
  std::vector<Detection> kept;
  image_of.reserve(annotations.size());
  kept.reserve(annotations.size());
  const JsonPath annotations_path = root.Field("annotations");
  for (size_t k = 0; k < annotations.size(); ++k) {
    const RawAnnotation& a = annotations[k];
    const std::optional<size_t> image = gt.FindById(a.image_id);
    if (!image) {
      input.Fail(annotations_path.Index(static_cast<int64_t>(k)).Field("image_id"),
                 "image id " + std::to_string(a.image_id) + " is not listed in \"images\"");
    }
    if (filter) {
      if (a.category_id < 0) {
        input.Fail(annotations_path.Index(static_cast<int64_t>(k)),
                   "missing field \"category_id\", needed to map class names");
      }
      if (!vehicle_categories.contains(a.category_id)) continue;
    }
    image_of.push_back(static_cast<uint32_t>(*image));
    kept.push_back(a.detection);
  }
  gt.SetBoxes(kept, image_of);
  return gt;
}

PredictionSet ReadCocoResults(const std::string& path, const GroundTruthSet& gt,
                              const ResultsReadOptions& options) {
  JsonInput input(path);
  const JsonPath root;
  std::vector<Detection> boxes;
  std::vector<uint32_t> image_of;
  std::vector<uint32_t> file_position;  // filled only once a prediction is dropped
  PredictionSet preds;
  preds.path = path;

  od::array array = input.RootArray();
  const size_t count = CountElements(input, array, root);
  boxes.reserve(count);
  image_of.reserve(count);
  ForEachElement(input, array, root, [&](od::value e, const JsonPath& where) {
    ++preds.num_read;
    Detection d;
    bool has_bbox = false, has_score = false, has_image = false;
    std::optional<size_t> image;
    std::string unknown;
    ForEachMember(input, input.Object(e, where), where,
                  [&](std::string_view k, od::value v, const JsonPath& w) {
                    if (k == "image_id") {
                      has_image = true;
                      od::json_type type;
                      if (const auto error = v.type().get(type)) input.Fail(error, w, "an image id");
                      if (type == od::json_type::number) {
                        const int64_t id = input.Integer(v, w);
                        image = gt.FindById(id);
                        if (!image) unknown = "image id " + std::to_string(id);
                      } else if (type == od::json_type::string) {
                        const std::string_view key = input.String(v, w);
                        image = gt.FindByKey(key);
                        if (!image) image = gt.FindByKey(StripExtension(key));
                        if (!image) unknown = "image key \"" + std::string(key) + "\"";
                      } else {
                        input.Fail(w, "expected an integer id or a string key");
                      }
                    } else if (k == "bbox") {
                      d.box = ReadCocoBox(input, v, w);
                      has_bbox = true;
                    } else if (k == "score") {
                      d.score = input.Number(v, w);
                      has_score = true;
                    } else if (k == "category_id") {
                      input.Integer(v, w);
                    }
                  });
    if (!has_image) input.Fail(where, "missing required field \"image_id\"");
    if (!has_bbox) input.Fail(where, "missing required field \"bbox\"");
    if (!has_score) input.Fail(where, "missing required field \"score\"");
    if (!image) {
      if (!options.drop_unknown_images) {
        input.Fail(where.Field("image_id"),
                   unknown + " is not in the ground truth (" + gt.path +
                       "); pass --drop-unknown to drop such predictions");
      }
      if (preds.num_dropped_unknown++ == 0) {
        file_position.resize(boxes.size());
        std::iota(file_position.begin(), file_position.end(), 0u);
      }
      return;
    }
    if (preds.num_dropped_unknown > 0) file_position.push_back(static_cast<uint32_t>(preds.num_read - 1));
    boxes.push_back(d);
    image_of.push_back(static_cast<uint32_t>(*image));
  });
  input.ExpectEnd();
  preds.Assign(gt.NumImages(), boxes, image_of, file_position);
  return preds;
}

}  // namespace avdet
