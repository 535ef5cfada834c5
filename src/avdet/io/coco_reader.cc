#include "avdet/io/coco_reader.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <optional>
#include <numeric>
#include <unordered_map>

#include "avdet/core/error.h"
#include "avdet/io/image_keys.h"
#include "avdet/io/json_input.h"
#include "avdet/io/mapped_file.h"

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
  // A parser of its own, whose index (four bytes per token of the file) goes
  // when the reading ends, on any thread.
  JsonInput input(path, JsonInput::kOwnParser);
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
        if ((images.size() & 4095) == 0) input.ReleaseRead();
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
        if ((annotations.size() & 4095) == 0) input.ReleaseRead();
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
  if (std::is_sorted(order.begin(), order.end())) {
    sorted = std::move(images);  // ids ascending in the file, as most writers write them
  } else {
    sorted.reserve(images.size());
    for (size_t i : order) sorted.push_back(std::move(images[i]));
  }

  GroundTruthSet gt;
  gt.source = GroundTruthSource::kCoco;
  gt.path = path;
  // Labels: one per category, in "categories" order, named by its name, or
  // by its name and id where categories share a name (CocoClassNames: each
  // id is its own class, as pycocotools scores it); a category without boxes
  // is listed too. Without categories, the ids as text.
  const std::vector<std::string> class_names = CocoClassNames(categories);
  CategoryNames listed{"\"categories\"", "gt", {}};
  std::unordered_map<std::string_view, size_t> class_of;  // class name -> first category
  for (size_t k = 0; k < categories.size(); ++k) {
    if (const auto [it, inserted] = class_of.emplace(class_names[k], k); !inserted) {
      const size_t j = it->second;
      input.Fail(root.Field("categories").Index(static_cast<int64_t>(k)).Field("name"),
                 "categories " + std::to_string(categories[j].first) + " and " + std::to_string(categories[k].first) +
                     " would both be the class \"" + PrintableText(class_names[k]) +
                     "\" (a shared name is told apart by its id); give each category its own name");
    }
    listed.categories.emplace_back(categories[k].first, class_names[k]);
  }
  gt.coco_categories = std::move(categories);
  CategoryLabels labels(&listed);
  for (const std::string& name : class_names) labels.ForName(name);
  if (zero_id_annotations > 0) {
    gt.notes.push_back(path + ": " + std::to_string(zero_id_annotations) +
                       " annotation(s) have id 0, which pycocotools never matches (it records matches "
                       "by id and tests > 0); avdet matches them like any other, so its figures differ "
                       "from pycocotools' on this file");
  }
  gt.Assign(std::move(sorted), {}, std::vector<uint32_t>(order.size() + 1, 0));
  // Group annotations by image, keeping file order within each image.
  std::vector<uint32_t> image_of;
  image_of.reserve(annotations.size());
  const JsonPath annotations_path = root.Field("annotations");
  bool have_last_category = false;
  int64_t last_category = 0;
  int32_t last_label = kNoLabel;
  for (size_t k = 0; k < annotations.size(); ++k) {
    RawAnnotation& a = annotations[k];
    const std::optional<size_t> image = gt.FindById(a.image_id);
    if (!image) {
      input.Fail(annotations_path.Index(static_cast<int64_t>(k)).Field("image_id"),
                 "image id " + std::to_string(a.image_id) + " is not listed in \"images\"");
    }
    if (a.has_category && have_last_category && a.category_id == last_category) {
      a.detection.label = last_label;  // runs of one class, as most files have them
    } else if (a.has_category) {
      if (const std::optional<int32_t> label = labels.ForId(a.category_id)) {
        a.detection.label = *label;
      } else if (has_categories) {
        input.Fail(annotations_path.Index(static_cast<int64_t>(k)).Field("category_id"),
                   "category id " + std::to_string(a.category_id) + " is not listed in \"categories\" (ids: " +
                       listed.ListIds() + ")");
      } else {
        a.detection.label = labels.ForName(std::to_string(a.category_id));
      }
      have_last_category = true;
      last_category = a.category_id;
      last_label = a.detection.label;
    }
    image_of.push_back(static_cast<uint32_t>(*image));
  }
  gt.SetBoxesBy(image_of, [&](uint32_t k) { return annotations[k].detection; });
  gt.class_names = std::move(labels.class_names());
  return gt;
}

// One element of a results file as parsed, before its image and class are
// known.
struct ParsedPrediction {
  enum : uint8_t { kNumericId = 1, kStringKey = 2, kCategory = 4 };
  Box box;
  double score = 0;
  int64_t image = 0;     // the integer image_id, or (kStringKey) the index of the key string
  int64_t category = 0;  // with kCategory
  int32_t file_name = -1;  // index of the Ultralytics file_name string; -1: none
  uint8_t flags = 0;
};

struct ResultsParse::Chunk {
  size_t begin = 0, end = 0;  // bytes of the file
  bool ok = false;            // parsed without a fault
  std::vector<ParsedPrediction> predictions;
  std::vector<std::string> strings;  // the string keys and file names, by index
  // A fault, when reading in one piece: its exception, with the element it
  // met (read as far as it got) when inside one.
  std::exception_ptr error;
  std::optional<ParsedPrediction> failed;
  // While an element is read: it (ParseElements' own, for the fault).
  const ParsedPrediction* current = nullptr;
};

namespace {

bool JsonSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

// The first place in [from, limit) where "}" "," whitespace... "{" separates
// two objects: the comma's offset; nullopt if none.
std::optional<size_t> FindCut(std::string_view text, size_t from, size_t limit) {
  limit = std::min(limit, text.size());
  for (size_t p = std::max<size_t>(from, 1); p + 2 < limit; ++p) {
    const void* hit = std::memchr(text.data() + p, ',', limit - 2 - p);
    if (!hit) return std::nullopt;
    p = static_cast<size_t>(static_cast<const char*>(hit) - text.data());
    if (text[p - 1] != '}' || !JsonSpace(text[p + 1])) continue;
    size_t q = p + 1;
    while (q < text.size() && JsonSpace(text[q])) ++q;
    if (q < text.size() && text[q] == '{') return p;
  }
  return std::nullopt;
}

// Walks the top-level array of `input` into `chunk`, each element read into
// *element first. A fault throws, chunk->current (then `element`) holding
// the element it met as far as read, or null between elements.
void ParseElements(JsonInput& input, ResultsParse::Chunk* chunk, ParsedPrediction* element) {
  const JsonPath root;
  od::array array = input.RootArray();
  // Not reserved: an upper bound (one element per 40 bytes, the shortest)
  // is four times what a results file holds, and on huge pages the system
  // would commit the untouched rest of a chunk's reservation too.
  chunk->predictions.reserve(input.text_size() / 100 + 16);  // a first guess: vectors grow
  ParsedPrediction& p = *element;
  ForEachElement(input, array, root, [&](od::value e, const JsonPath& where) {
    p = ParsedPrediction{};
    chunk->current = &p;  // the element a fault meets, as far as read
    bool has_bbox = false, has_score = false, has_image = false;
    ForEachMember(input, input.Object(e, where), where,
                  [&](std::string_view k, od::value v, const JsonPath& w) {
                    if (k == "image_id") {
                      has_image = true;
                      od::json_type type;
                      if (const auto error = v.type().get(type)) input.Fail(error, w, "an image id");
                      if (type == od::json_type::number) {
                        p.image = input.Integer(v, w);
                        p.flags |= ParsedPrediction::kNumericId;
                      } else if (type == od::json_type::string) {
                        p.image = static_cast<int64_t>(chunk->strings.size());
                        chunk->strings.emplace_back(input.String(v, w));
                        p.flags |= ParsedPrediction::kStringKey;
                      } else {
                        input.Fail(w, "expected an integer id or a string key");
                      }
                    } else if (k == "bbox") {
                      p.box = ReadCocoBox(input, v, w);
                      has_bbox = true;
                    } else if (k == "score") {
                      p.score = input.Number(v, w);
                      has_score = true;
                    } else if (k == "category_id") {
                      p.category = input.Integer(v, w);
                      p.flags |= ParsedPrediction::kCategory;
                    } else if (k == "file_name") {
                      const std::string_view name = input.String(v, w);
                      if (!name.empty()) {  // an empty name finds nothing
                        p.file_name = static_cast<int32_t>(chunk->strings.size());
                        chunk->strings.emplace_back(name);
                      }
                    }
                  });
    if (!has_image) input.Fail(where, "missing required field \"image_id\"");
    if (!has_bbox) input.Fail(where, "missing required field \"bbox\"");
    if (!has_score) input.Fail(where, "missing required field \"score\"");
    chunk->predictions.push_back(p);
    chunk->current = nullptr;
  });
  input.ExpectEnd();
}

}  // namespace

ResultsParse::ResultsParse(std::string path, size_t chunk_bytes)
    : path_(std::move(path)), file_(std::make_unique<MappedFile>(path_)) {
  const std::string_view text = file_->view();
  chunk_bytes = std::max<size_t>(chunk_bytes, 4096);
  // Cuts about chunk_bytes apart, each checked by the chunks' parses.
  std::vector<size_t> cuts;
  for (size_t target = chunk_bytes; target + chunk_bytes / 2 < text.size(); target += chunk_bytes) {
    if (!cuts.empty() && target <= cuts.back() + 2) continue;
    const std::optional<size_t> cut = FindCut(text, target, target + chunk_bytes / 2);
    if (!cut) continue;
    // The comma ends the chunk before as "]", the space after it starts the next as "[".
    if (!file_->SetByte(*cut, ']')) break;
    overwritten_.emplace_back(*cut, ',');
    overwritten_.emplace_back(*cut + 1, text[*cut + 1]);
    if (!file_->SetByte(*cut + 1, '[')) {
      file_->SetByte(*cut, ',');
      overwritten_.pop_back();
      overwritten_.pop_back();
      break;
    }
    cuts.push_back(*cut);
  }
  size_t begin = 0;
  for (size_t k = 0; k <= cuts.size(); ++k) {
    auto chunk = std::make_unique<Chunk>();
    chunk->begin = begin;
    chunk->end = k < cuts.size() ? cuts[k] + 1 : text.size();
    begin = chunk->end;
    max_chunk_ = std::max(max_chunk_, chunk->end - chunk->begin);
    chunks_.push_back(std::move(chunk));
  }
}

ResultsParse::~ResultsParse() = default;

void ResultsParse::ParseChunk(Chunk* chunk) {
  try {
    ReserveThreadParser(max_chunk_);
    const size_t readable = file_->size() - chunk->begin + simdjson::SIMDJSON_PADDING;
    JsonInput input(path_, simdjson::padded_string_view(file_->data() + chunk->begin, chunk->end - chunk->begin,
                                                        readable));
    ParsedPrediction element;
    ParseElements(input, chunk, &element);
    chunk->ok = true;
  } catch (...) {
    chunk->ok = false;  // read again whole, in Resolve
  }
  chunk->current = nullptr;
  // The text is read: let its pages go (not those of the cuts' bytes).
  file_->Release(chunk->begin + 1, chunk->end - 1);
}

bool ResultsParse::ParseNext() {
  const size_t i = next_.fetch_add(1);
  if (i >= chunks_.size()) return false;
  ParseChunk(chunks_[i].get());
  return true;
}

PredictionSet ResultsParse::Resolve(const GroundTruthSet& gt, const ResultsReadOptions& options) {
  while (ParseNext()) {
  }
  // A file that shrank while its chunks were read: zeros were read past its
  // end, and no fault in them is the text's.
  file_->CheckUnchanged();
  bool ok = true;
  for (const auto& chunk : chunks_) ok = ok && chunk->ok;
  if (!ok) {
    // Read again in one piece, from the bytes as the file has them.
    for (auto it = overwritten_.rbegin(); it != overwritten_.rend(); ++it) file_->SetByte(it->first, it->second);
    overwritten_.clear();
    auto whole = std::make_unique<Chunk>();
    whole->end = file_->size();
    ParsedPrediction at_fault;
    try {
      JsonInput input(path_, file_->padded());
      ParseElements(input, whole.get(), &at_fault);
    } catch (...) {
      whole->error = std::current_exception();
      if (whole->current) whole->failed = at_fault;
    }
    file_->CheckUnchanged();
    chunks_.clear();
    chunks_.push_back(std::move(whole));
  }

  const std::string& path = path_;
  const JsonPath root;
  const ImageKeyResolver resolver(gt);
  CategoryLabels labels(options.categories);
  PredictionSet preds;
  preds.path = path;
  size_t total = 0;
  for (const auto& chunk : chunks_) total += chunk->predictions.size();
  std::vector<const ParsedPrediction*> kept;
  std::vector<int32_t> kept_labels;
  std::vector<uint32_t> image_of;
  std::vector<uint32_t> file_position;  // filled only once a prediction is dropped
  kept.reserve(total);
  kept_labels.reserve(total);
  image_of.reserve(total);

  // The image of `p` (element `index`) by its image_id, as found.
  auto find_image = [&](const Chunk& chunk, const ParsedPrediction& p, int64_t index, std::string* unknown) {
    std::optional<size_t> image;
    const auto where = [&] { return root.Index(index).Field("image_id").ToString(); };
    if (p.flags & ParsedPrediction::kNumericId) {
      // Rule 1 straight from the ground truth's index, as resolver.ById reads
      // it, without wrapping the message's place in a std::function.
      image = gt.HasIds() ? gt.FindById(p.image) : resolver.ById(p.image, path, where);
      if (!image && unknown) *unknown = "image id " + std::to_string(p.image);
    } else if (p.flags & ParsedPrediction::kStringKey) {
      const std::string& key = chunk.strings[static_cast<size_t>(p.image)];
      image = resolver.ByKey(key, path, where);
      if (!image && unknown) *unknown = "image key \"" + PrintableText(key) + "\"";
    }
    return image;
  };

  bool have_last_category = false;
  int64_t last_category = 0;
  int32_t last_label = kNoLabel;
  int64_t index = 0;
  for (const auto& chunk_ptr : chunks_) {
    const Chunk& chunk = *chunk_ptr;
    for (const ParsedPrediction& p : chunk.predictions) {
      const JsonPath where = root.Index(index);
      ++preds.num_read;
      std::string unknown;
      std::optional<size_t> image = find_image(chunk, p, index, &unknown);
      if (!image && p.file_name >= 0) {
        image = resolver.ByKey(chunk.strings[static_cast<size_t>(p.file_name)], path,
                               [&] { return where.Field("file_name").ToString(); });
      }
      int32_t label_of = kNoLabel;
      if ((p.flags & ParsedPrediction::kCategory) && have_last_category && p.category == last_category) {
        label_of = last_label;  // most files hold a class or a few, runs of each
      } else if (p.flags & ParsedPrediction::kCategory) {
        const std::optional<int32_t> label = labels.ForId(p.category);
        if (!label) {
          std::vector<int64_t> ids = ResultsCategoryIds(path);
          ids.push_back(p.category);
          const std::string hint = CategoryFitHint(ids, CandidateCategories(gt, *options.categories));
          throw InputError(path, where.Field("category_id").ToString(),
                           "category id " + std::to_string(p.category) + " is not among " +
                               options.categories->description + " (ids: " + options.categories->ListIds() + ")" +
                               (hint.empty() ? "" : "; " + hint));
        }
        label_of = *label;
        have_last_category = true;
        last_category = p.category;
        last_label = label_of;
      }
      if (!image) {
        if (!options.drop_unknown_images) {
          std::string example;
          if (gt.NumImages() > 0) {
            const ImageInfo& first = gt.images()[0];
            example = first.id ? "; its images have ids such as " + std::to_string(*first.id) +
                                     " and keys such as \"" + PrintableText(first.key) + "\""
                               : "; its images have keys such as \"" + PrintableText(first.key) + "\"";
          }
          throw InputError(path, where.Field("image_id").ToString(),
                           unknown + " is not in the ground truth (" + gt.path + ")" + example +
                               "; pass --drop-unknown to drop such predictions");
        }
        if (preds.num_dropped_unknown++ == 0) {
          file_position.resize(kept.size());
          std::iota(file_position.begin(), file_position.end(), 0u);
        }
        ++index;
        continue;
      }
      if (preds.num_dropped_unknown > 0) file_position.push_back(static_cast<uint32_t>(preds.num_read - 1));
      kept.push_back(&p);
      kept_labels.push_back(label_of);
      image_of.push_back(static_cast<uint32_t>(*image));
      ++index;
    }
    if (chunk.error) {
      // The element the fault met: its image was looked up before the fault.
      if (chunk.failed) find_image(chunk, *chunk.failed, index, nullptr);
      std::rethrow_exception(chunk.error);
    }
  }
  preds.num_category_ids = labels.NumIds();
  preds.class_names = std::move(labels.class_names());
  preds.AssignBy(gt.NumImages(), image_of, file_position, [&](uint32_t k) {
    const ParsedPrediction& p = *kept[k];
    Detection d;
    d.box = p.box;
    d.score = p.score;
    d.label = kept_labels[k];
    return d;
  });
  return preds;
}

PredictionSet ReadCocoResults(const std::string& path, const GroundTruthSet& gt,
                              const ResultsReadOptions& options) {
  ResultsParse parse(path);
  return parse.Resolve(gt, options);
}

}  // namespace avdet
