#include "avdet/io/coco_reader.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <unordered_map>

#include "avdet/core/error.h"
#include "avdet/io/image_keys.h"
#include "avdet/io/json_input.h"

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
  int64_t category_id;  // meaningful when has_category
  bool has_category;
  Detection detection;
};

// A COCO [x, y, w, h] array of four finite numbers with w, h >= 0.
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

// The distinct category ids of a results file, as far as it reads: for the
// message of an unknown id, which names the sources that know them all.
std::vector<int64_t> ResultsCategoryIds(const std::string& path) {
  std::vector<int64_t> ids;
  try {
    JsonInput input(path);
    const JsonPath root;
    ForEachElement(input, input.RootArray(), root, [&](od::value e, const JsonPath& where) {
      ForEachMember(input, input.Object(e, where), where, [&](std::string_view k, od::value v, const JsonPath& w) {
        if (k == "category_id") ids.push_back(input.Integer(v, w));
      });
    });
  } catch (const InputError&) {
    // The reading stops at the fault; the ids before it are the ones known.
  }
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  return ids;
}

}  // namespace

GroundTruthSet ReadCocoGroundTruth(const std::string& path) {
  JsonInput input(path);
  const JsonPath root;
  std::vector<ImageInfo> images;
  std::vector<RawAnnotation> annotations;
  std::vector<std::pair<int64_t, std::string>> categories;
  bool has_images = false, has_annotations = false, has_categories = false;
  int64_t zero_id_annotations = 0;

  ForEachMember(input, input.RootObject(), root, [&](std::string_view key, od::value value,
                                                     const JsonPath& at) {
    if (key == "images") {
      has_images = true;
      od::array array = input.Array(value, at);
      images.reserve(input.text_size() / 40 + 1);  // an upper bound: reserved, not touched (no counting pass)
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
      annotations.reserve(input.text_size() / 40 + 1);
      ForEachElement(input, array, at, [&](od::value e, const JsonPath& where) {
        RawAnnotation a{0, 0, false, {}};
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
                          a.has_category = true;
                        } else if (k == "area") {
                          const double area = input.Number(v, w);
                          if (area < 0) input.Fail(w, "expected an area >= 0");
                          a.detection.area = area;
                        } else if (k == "id") {
                          if (input.Integer(v, w) == 0) ++zero_id_annotations;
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
        bool has_name = false;
        ForEachMember(input, input.Object(e, where), where,
                      [&](std::string_view k, od::value v, const JsonPath& w) {
                        if (k == "id") id = input.Integer(v, w);
                        if (k == "name") {
                          name = input.String(v, w);
                          has_name = true;
                        }
                      });
        if (!id) input.Fail(where, "missing required field \"id\"");
        if (!has_name) input.Fail(where, "missing required field \"name\"");
        for (const auto& [other, other_name] : categories) {
          if (other == *id) input.Fail(where.Field("id"), "duplicated category id " + std::to_string(*id));
        }
        categories.emplace_back(*id, std::move(name));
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

  GroundTruthSet gt;
  gt.source = GroundTruthSource::kCoco;
  gt.path = path;
  gt.coco_categories = categories;
  // Labels: one per distinct category name, in "categories" order (two ids
  // with one name are one class, and a category without boxes is listed
  // too); without categories, the ids as text.
  const CategoryNames listed{"\"categories\"", "gt", categories};
  CategoryLabels labels(&listed);
  for (const auto& entry : categories) labels.ForName(entry.second);
  if (zero_id_annotations > 0) {
    gt.notes.push_back(path + ": " + std::to_string(zero_id_annotations) +
                       " annotation(s) have id 0, which pycocotools never matches (it records matches "
                       "by id and tests > 0); avdet matches them like any other, so its figures differ "
                       "from pycocotools' on this file");
  }
  gt.Assign(std::move(sorted), {}, std::vector<uint32_t>(order.size() + 1, 0));
  // Group annotations by image, keeping file order within each image.
  std::vector<uint32_t> image_of;
  std::vector<Detection> kept;
  image_of.reserve(annotations.size());
  kept.reserve(annotations.size());
  const JsonPath annotations_path = root.Field("annotations");
  for (size_t k = 0; k < annotations.size(); ++k) {
    RawAnnotation& a = annotations[k];
    const std::optional<size_t> image = gt.FindById(a.image_id);
    if (!image) {
      input.Fail(annotations_path.Index(static_cast<int64_t>(k)).Field("image_id"),
                 "image id " + std::to_string(a.image_id) + " is not listed in \"images\"");
    }
    if (a.has_category) {
      if (const std::optional<int32_t> label = labels.ForId(a.category_id)) {
        a.detection.label = *label;
      } else if (has_categories) {
        input.Fail(annotations_path.Index(static_cast<int64_t>(k)).Field("category_id"),
                   "category id " + std::to_string(a.category_id) + " is not listed in \"categories\" (ids: " +
                       listed.ListIds() + ")");
      } else {
        a.detection.label = labels.ForName(std::to_string(a.category_id));
      }
    }
    image_of.push_back(static_cast<uint32_t>(*image));
    kept.push_back(a.detection);
  }
  gt.SetBoxes(kept, image_of);
  gt.class_names = std::move(labels.class_names());
  return gt;
}

PredictionSet ReadCocoResults(const std::string& path, const GroundTruthSet& gt,
                              const ResultsReadOptions& options) {
  JsonInput input(path);
  return ReadCocoResults(input, gt, options);
}

PredictionSet ReadCocoResults(JsonInput& input, const GroundTruthSet& gt, const ResultsReadOptions& options) {
  const std::string& path = input.path();
  const JsonPath root;
  const ImageKeyResolver resolver(gt);
  std::vector<Detection> boxes;
  std::vector<uint32_t> image_of;
  std::vector<uint32_t> file_position;  // filled only once a prediction is dropped
  PredictionSet preds;
  preds.path = path;
  CategoryLabels labels(options.categories);

  od::array array = input.RootArray();
  // At most one prediction per 40 bytes of text (the shortest element,
  // {"image_id":1,"bbox":[0,0,1,1],"score":1}, is 40): reserved, not
  // touched, instead of a counting pass over the whole array.
  const size_t most = input.text_size() / 40 + 1;
  boxes.reserve(most);
  image_of.reserve(most);
  ForEachElement(input, array, root, [&](od::value e, const JsonPath& where) {
    ++preds.num_read;
    Detection d;
    bool has_bbox = false, has_score = false, has_image = false;
    std::optional<size_t> image;
    std::optional<int64_t> category;
    std::string unknown;
    std::string file_name;
    ForEachMember(input, input.Object(e, where), where,
                  [&](std::string_view k, od::value v, const JsonPath& w) {
                    if (k == "image_id") {
                      has_image = true;
                      od::json_type type;
                      if (const auto error = v.type().get(type)) input.Fail(error, w, "an image id");
                      if (type == od::json_type::number) {
                        const int64_t id = input.Integer(v, w);
                        image = resolver.ById(id, path, [&] { return w.ToString(); });
                        if (!image) unknown = "image id " + std::to_string(id);
                      } else if (type == od::json_type::string) {
                        const std::string_view key = input.String(v, w);
                        image = resolver.ByKey(key, path, [&] { return w.ToString(); });
                        if (!image) unknown = "image key \"" + PrintableText(key) + "\"";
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
                      category = input.Integer(v, w);
                    } else if (k == "file_name") {
                      file_name = input.String(v, w);
                    }
                  });
    if (!has_image) input.Fail(where, "missing required field \"image_id\"");
    if (!has_bbox) input.Fail(where, "missing required field \"bbox\"");
    if (!has_score) input.Fail(where, "missing required field \"score\"");
    if (!image && !file_name.empty()) {
      image = resolver.ByKey(file_name, path, [&] { return where.Field("file_name").ToString(); });
    }
    if (category) {
      const std::optional<int32_t> label = labels.ForId(*category);
      if (!label) {
        std::vector<int64_t> ids = ResultsCategoryIds(path);
        ids.push_back(*category);
        const std::string hint = CategoryFitHint(ids, CandidateCategories(gt, *options.categories));
        input.Fail(where.Field("category_id"),
                   "category id " + std::to_string(*category) + " is not among " + options.categories->description +
                       " (ids: " + options.categories->ListIds() + ")" + (hint.empty() ? "" : "; " + hint));
      }
      d.label = *label;
    }
    if (!image) {
      if (!options.drop_unknown_images) {
        std::string example;
        if (gt.NumImages() > 0) {
          const ImageInfo& first = gt.images()[0];
          example = first.id ? "; its images have ids such as " + std::to_string(*first.id) + " and keys such as \"" +
                                   PrintableText(first.key) + "\""
                             : "; its images have keys such as \"" + PrintableText(first.key) + "\"";
        }
        input.Fail(where.Field("image_id"),
                   unknown + " is not in the ground truth (" + gt.path + ")" + example +
                       "; pass --drop-unknown to drop such predictions");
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
  preds.num_category_ids = labels.NumIds();
  preds.class_names = std::move(labels.class_names());
  preds.Assign(gt.NumImages(), boxes, image_of, file_position);
  return preds;
}

}  // namespace avdet
