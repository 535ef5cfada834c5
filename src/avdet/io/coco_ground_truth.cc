// COCO ground truth (coco_reader.h): read in one pass, or in parts on
// several threads (CocoGroundTruthParse).
#include <algorithm>
#include <cstring>
#include <exception>
#include <functional>
#include <numeric>
#include <optional>
#include <unordered_map>

#include "avdet/core/error.h"
#include "avdet/io/coco_json.h"
#include "avdet/io/coco_reader.h"
#include "avdet/io/image_keys.h"
#include "avdet/io/json_input.h"
#include "avdet/io/mapped_file.h"

namespace avdet {
namespace {

namespace od = simdjson::ondemand;
using coco_json::ForEachElement;
using coco_json::ForEachMember;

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

}  // namespace

// Named (not anonymous): CocoGroundTruthParse::Piece holds them.
namespace coco_ground_truth {

struct RawAnnotation {
  int64_t image_id;
  int64_t category_id;  // meaningful when has_category
  bool has_category;
  Detection detection;
};

// The members of a ground-truth object as read, before images are sorted
// and annotations grouped by image. Annotations come in runs: one per
// "annotations" array, or per chunk of one.
struct GtMembers {
  std::vector<ImageInfo> images;
  std::vector<std::vector<RawAnnotation>> annotation_runs;
  std::vector<std::pair<int64_t, std::string>> categories;
  bool has_images = false, has_annotations = false, has_categories = false;
  int64_t zero_id_annotations = 0;
};

}  // namespace coco_ground_truth

namespace {

using coco_ground_truth::GtMembers;
using coco_ground_truth::RawAnnotation;
using coco_json::JsonSpace;

RawAnnotation ReadAnnotation(JsonInput& input, od::value e, const JsonPath& where, int64_t* zero_ids) {
  RawAnnotation a{0, 0, false, {}};
  bool has_image_id = false, has_bbox = false;
  ForEachMember(input, input.Object(e, where), where, [&](std::string_view k, od::value v, const JsonPath& w) {
    if (k == "image_id") {
      a.image_id = input.Integer(v, w);
      has_image_id = true;
    } else if (k == "bbox") {
      a.detection.box = coco_json::ReadCocoBox(input, v, w);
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
      if (input.Integer(v, w) == 0) ++*zero_ids;
    }
  });
  if (!has_image_id) input.Fail(where, "missing required field \"image_id\"");
  if (!has_bbox) input.Fail(where, "missing required field \"bbox\"");
  return a;
}

// One member of the root object: images, annotations and categories are
// read, every other member skipped.
void ReadGtMember(JsonInput& input, std::string_view key, od::value value, const JsonPath& at, GtMembers* m) {
  if (key == "images") {
    m->has_images = true;
    od::array array = input.Array(value, at);
    m->images.reserve(m->images.size() + input.text_size() / 40 + 1);  // an upper bound: reserved, not touched
    ForEachElement(input, array, at, [&](od::value e, const JsonPath& where) {
      ImageInfo info;
      bool has_id = false;
      ForEachMember(input, input.Object(e, where), where, [&](std::string_view k, od::value v, const JsonPath& w) {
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
      m->images.push_back(std::move(info));
      if ((m->images.size() & 4095) == 0) input.ReleaseRead();
    });
  } else if (key == "annotations") {
    m->has_annotations = true;
    od::array array = input.Array(value, at);
    std::vector<RawAnnotation>& run = m->annotation_runs.emplace_back();
    run.reserve(input.text_size() / 40 + 1);
    ForEachElement(input, array, at, [&](od::value e, const JsonPath& where) {
      run.push_back(ReadAnnotation(input, e, where, &m->zero_id_annotations));
      if ((run.size() & 4095) == 0) input.ReleaseRead();
    });
  } else if (key == "categories") {
    m->has_categories = true;
    ForEachElement(input, input.Array(value, at), at, [&](od::value e, const JsonPath& where) {
      std::optional<int64_t> id;
      std::string name;
      bool has_name = false;
      ForEachMember(input, input.Object(e, where), where, [&](std::string_view k, od::value v, const JsonPath& w) {
        if (k == "id") id = input.Integer(v, w);
        if (k == "name") {
          name = input.String(v, w);
          has_name = true;
        }
      });
      if (!id) input.Fail(where, "missing required field \"id\"");
      if (!has_name) input.Fail(where, "missing required field \"name\"");
      for (const auto& [other, other_name] : m->categories) {
        if (other == *id) input.Fail(where.Field("id"), "duplicated category id " + std::to_string(*id));
      }
      m->categories.emplace_back(*id, std::move(name));
    });
  }
}

// Every member of the root object of `input`, which holds nothing after it.
void ReadGtObject(JsonInput& input, GtMembers* m) {
  const JsonPath root;
  ForEachMember(input, input.RootObject(), root,
                [&](std::string_view key, od::value value, const JsonPath& at) { ReadGtMember(input, key, value, at, m); });
  input.ExpectEnd();
}

// The set from the members as read: images sorted by id, annotations
// grouped by image in file order, classes named. `fail` throws the error
// of a place in the file.
GroundTruthSet AssembleGt(const std::string& path, GtMembers&& m,
                          const std::function<void(const JsonPath&, const std::string&)>& fail) {
  const JsonPath root;
  if (!m.has_images) fail(root, "missing required field \"images\"");
  if (!m.has_annotations) fail(root, "missing required field \"annotations\"");
  std::vector<ImageInfo>& images = m.images;

  // pycocotools evaluates images in ascending id order.
  std::vector<size_t> order(images.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return *images[a].id < *images[b].id; });
  for (size_t k = 1; k < order.size(); ++k) {
    if (*images[order[k]].id == *images[order[k - 1]].id) {
      const JsonPath images_path = root.Field("images");
      fail(images_path.Index(static_cast<int64_t>(std::max(order[k], order[k - 1]))).Field("id"),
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
  std::vector<std::pair<int64_t, std::string>>& categories = m.categories;
  const std::vector<std::string> class_names = CocoClassNames(categories);
  CategoryNames listed{"\"categories\"", "gt", {}};
  std::unordered_map<std::string_view, size_t> class_of;  // class name -> first category
  for (size_t k = 0; k < categories.size(); ++k) {
    if (const auto [it, inserted] = class_of.emplace(class_names[k], k); !inserted) {
      const size_t j = it->second;
      fail(root.Field("categories").Index(static_cast<int64_t>(k)).Field("name"),
           "categories " + std::to_string(categories[j].first) + " and " + std::to_string(categories[k].first) +
               " would both be the class \"" + PrintableText(class_names[k]) +
               "\" (a shared name is told apart by its id); give each category its own name");
    }
    listed.categories.emplace_back(categories[k].first, class_names[k]);
  }
  gt.coco_categories = std::move(categories);
  CategoryLabels labels(&listed);
  for (const std::string& name : class_names) labels.ForName(name);
  if (m.zero_id_annotations > 0) {
    gt.notes.push_back(path + ": " + std::to_string(m.zero_id_annotations) +
                       " annotation(s) have id 0, which pycocotools never matches (it records matches "
                       "by id and tests > 0); avdet matches them like any other, so its figures differ "
                       "from pycocotools' on this file");
  }
  gt.Assign(std::move(sorted), {}, std::vector<uint32_t>(order.size() + 1, 0));
  // Group annotations by image, keeping file order within each image.
  size_t total = 0;
  for (const auto& run : m.annotation_runs) total += run.size();
  std::vector<uint32_t> image_of;
  image_of.reserve(total);
  const JsonPath annotations_path = root.Field("annotations");
  bool have_last_category = false;
  int64_t last_category = 0;
  int32_t last_label = kNoLabel;
  size_t k = 0;
  for (auto& run : m.annotation_runs) {
    for (RawAnnotation& a : run) {
      const std::optional<size_t> image = gt.FindById(a.image_id);
      if (!image) {
        fail(annotations_path.Index(static_cast<int64_t>(k)).Field("image_id"),
             "image id " + std::to_string(a.image_id) + " is not listed in \"images\"");
      }
      if (a.has_category && have_last_category && a.category_id == last_category) {
        a.detection.label = last_label;  // runs of one class, as most files have them
      } else if (a.has_category) {
        if (const std::optional<int32_t> label = labels.ForId(a.category_id)) {
          a.detection.label = *label;
        } else if (m.has_categories) {
          fail(annotations_path.Index(static_cast<int64_t>(k)).Field("category_id"),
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
      ++k;
    }
  }
  // SetBoxesBy asks for the boxes in order: a cursor over the runs.
  size_t run = 0, at = 0;
  gt.SetBoxesBy(image_of, [&](uint32_t) {
    while (at == m.annotation_runs[run].size()) ++run, at = 0;
    return m.annotation_runs[run][at++].detection;
  });
  gt.class_names = std::move(labels.class_names());
  return gt;
}

// Scanning from `from`, a place between two elements of an array (outside
// any string, at the array's own depth): the offset of the "]" that closes
// the array; nullopt if the text ends first or closes it with "}".
std::optional<size_t> FindArrayEnd(std::string_view text, size_t from) {
  int64_t depth = 0;
  for (size_t p = from; p < text.size(); ++p) {
    const char c = text[p];
    if (c == '"') {
      // To the closing quote, past escapes.
      for (++p; p < text.size() && text[p] != '"'; ++p) {
        if (text[p] == '\\') ++p;
      }
    } else if (c == '[' || c == '{') {
      ++depth;
    } else if (c == ']' || c == '}') {
      if (depth == 0) return c == ']' ? std::optional<size_t>(p) : std::nullopt;
      --depth;
    }
  }
  return std::nullopt;
}

}  // namespace

GroundTruthSet ReadCocoGroundTruth(const std::string& path) { return CocoGroundTruthParse(path).Take(); }

namespace {

// The whole text of `input` in one pass.
GroundTruthSet ReadGtInOnePass(JsonInput& input) {
  GtMembers m;
  ReadGtObject(input, &m);
  return AssembleGt(input.path(), std::move(m),
                    [&](const JsonPath& where, const std::string& what) { input.Fail(where, what); });
}

}  // namespace

GroundTruthSet ReadCocoGroundTruthInOnePass(const std::string& path) {
  // A parser of its own, whose index (four bytes per token of the file) goes
  // when the reading ends, on any thread.
  JsonInput input(path, JsonInput::kOwnParser);
  return ReadGtInOnePass(input);
}

struct CocoGroundTruthParse::Piece {
  enum Kind { kWhole, kMembers, kAnnotations } kind = kWhole;
  size_t begin = 0, end = 0;  // bytes of the file
  bool ok = false;
  coco_ground_truth::GtMembers members;                    // kMembers
  std::vector<coco_ground_truth::RawAnnotation> elements;  // kAnnotations
  int64_t zero_ids = 0;                 // kAnnotations
};

CocoGroundTruthParse::CocoGroundTruthParse(std::string path, size_t chunk_bytes)
    : path_(std::move(path)), file_(std::make_unique<MappedFile>(path_)) {
  chunk_bytes = std::max<size_t>(chunk_bytes, kMinChunkBytes);
  if (!Split(chunk_bytes)) {
    // The bytes as the file has them again: the one pass may read this copy.
    bool restored = true;
    for (auto it = overwritten_.rbegin(); it != overwritten_.rend(); ++it) {
      restored = file_->SetByte(it->first, it->second) && restored;
    }
    if (restored) overwritten_.clear();  // else the one pass maps the file afresh
    pieces_.clear();
    auto whole = std::make_unique<Piece>();
    whole->end = file_->size();
    pieces_.push_back(std::move(whole));
  }
}

CocoGroundTruthParse::~CocoGroundTruthParse() = default;

bool CocoGroundTruthParse::Split(size_t chunk_bytes) {
  const std::string_view text = file_->view();
  if (text.size() < 2 * chunk_bytes) return false;
  // The first `"annotations": [` of the text, and the place before it: the
  // root's "{" or a comma after the member before.
  constexpr std::string_view kKey = "\"annotations\"";
  size_t key = 0, open = 0;
  for (size_t from = 0;; from = key + 1) {
    key = text.find(kKey, from);
    if (key == std::string_view::npos) return false;
    size_t p = key + kKey.size();
    while (p < text.size() && JsonSpace(text[p])) ++p;
    if (p >= text.size() || text[p] != ':') continue;
    for (++p; p < text.size() && JsonSpace(text[p]);) ++p;
    if (p >= text.size() || text[p] != '[') continue;
    open = p;
    break;
  }
  size_t before = key;
  while (before > 0 && JsonSpace(text[before - 1])) --before;
  if (before == 0 || (text[before - 1] != ',' && text[before - 1] != '{')) return false;
  const size_t separator = before - 1;  // "{" or ","
  if (text[separator] == '{') {
    for (size_t p = 0; p < separator; ++p) {
      if (!JsonSpace(text[p])) return false;  // a nested object's member
    }
  }

  // The array in chunks, each checked by its parse; the last one ends at
  // the "]" found from the last cut.
  const std::vector<size_t> cuts = coco_json::CutArray(file_.get(), open, text.size() - chunk_bytes, chunk_bytes,
                                                       &overwritten_);
  if (cuts.empty()) return false;
  const std::optional<size_t> close = FindArrayEnd(text, cuts.back() + 2);
  if (!close) return false;
  // What follows the array: the root's "}" or a comma before more members.
  size_t after = *close + 1;
  while (after < text.size() && JsonSpace(text[after])) ++after;
  if (after >= text.size() || (text[after] != ',' && text[after] != '}')) return false;

  // The members before the array end in a "}" written over their comma;
  // those after it start with a "{" written over theirs.
  if (text[separator] == ',') {
    if (!file_->SetByte(separator, '}')) return false;
    overwritten_.emplace_back(separator, ',');
    auto prefix = std::make_unique<Piece>();
    prefix->kind = Piece::kMembers;
    prefix->end = separator + 1;
    pieces_.push_back(std::move(prefix));
  }
  size_t begin = open;
  for (size_t k = 0; k <= cuts.size(); ++k) {
    auto chunk = std::make_unique<Piece>();
    chunk->kind = Piece::kAnnotations;
    chunk->begin = begin;
    chunk->end = k < cuts.size() ? cuts[k] + 1 : *close + 1;
    begin = chunk->end;
    max_chunk_ = std::max(max_chunk_, chunk->end - chunk->begin);
    pieces_.push_back(std::move(chunk));
  }
  if (text[after] == ',') {
    if (!file_->SetByte(after, '{')) return false;
    overwritten_.emplace_back(after, ',');
    auto suffix = std::make_unique<Piece>();
    suffix->kind = Piece::kMembers;
    suffix->begin = after;
    suffix->end = text.size();
    pieces_.push_back(std::move(suffix));
  } else {
    for (size_t p = after + 1; p < text.size(); ++p) {
      if (!JsonSpace(text[p])) return false;  // content after the root: the whole reading names it
    }
  }
  split_ = true;
  return true;
}

void CocoGroundTruthParse::Run(Piece* piece) {
  if (piece->kind == Piece::kWhole) {
    try {
      if (file_->size() > 2 * kChunkBytes || !overwritten_.empty()) {
        result_ = ReadCocoGroundTruthInOnePass(path_);
      } else {
        // A small file with the thread's parser (its index is kept, as the
        // chunks' is): a process that reads it again allocates nothing.
        try {
          JsonInput input(path_, file_->padded());
          result_ = ReadGtInOnePass(input);
          file_->CheckUnchanged();
        } catch (const InputError&) {
          file_->CheckUnchanged();  // zeros where the file shrank are no fault of its text
          throw;
        }
      }
    } catch (...) {
      error_ = std::current_exception();
    }
    return;
  }
  try {
    const size_t readable = file_->size() - piece->begin + simdjson::SIMDJSON_PADDING;
    const simdjson::padded_string_view text(file_->data() + piece->begin, piece->end - piece->begin, readable);
    if (piece->kind == Piece::kMembers) {
      JsonInput input(path_, text, JsonInput::kOwnParser);
      ReadGtObject(input, &piece->members);
    } else {
      ReserveThreadParser(max_chunk_);
      JsonInput input(path_, text);
      piece->elements.reserve((piece->end - piece->begin) / 100 + 16);
      ForEachElement(input, input.RootArray(), JsonPath{}, [&](od::value e, const JsonPath& where) {
        piece->elements.push_back(ReadAnnotation(input, e, where, &piece->zero_ids));
      });
      input.ExpectEnd();
    }
    piece->ok = true;
  } catch (...) {
    piece->ok = false;  // read again whole, in Assemble
  }
  // The text is read: let its pages go (not those of the changed bytes).
  file_->Release(piece->begin + 1, piece->end - 1);
}

bool CocoGroundTruthParse::ParseNext() {
  const size_t i = next_.fetch_add(1);
  if (i >= pieces_.size()) return false;
  Run(pieces_[i].get());
  if (done_.fetch_add(1) + 1 == pieces_.size()) {
    Assemble();
    assembled_.store(true, std::memory_order_release);
  }
  return true;
}

void CocoGroundTruthParse::Assemble() {
  if (!split_) return;  // the whole reading's result or error
  try {
    file_->CheckUnchanged();
    bool ok = true;
    for (const auto& piece : pieces_) ok = ok && piece->ok;
    // The members before and after the array, with no key of one read in
    // the other (a repeated member is read in one pass, in order).
    const Piece* prefix = pieces_.front()->kind == Piece::kMembers ? pieces_.front().get() : nullptr;
    const Piece* suffix = pieces_.back()->kind == Piece::kMembers ? pieces_.back().get() : nullptr;
    if (ok && suffix) {
      const GtMembers& s = suffix->members;
      const GtMembers* p = prefix ? &prefix->members : nullptr;
      ok = !s.has_annotations && !(p && ((p->has_images && s.has_images) || (p->has_categories && s.has_categories)));
    }
    if (ok && prefix && prefix->members.has_annotations) ok = false;
    // (pieces_ itself stays: other threads may still ask it for a part.)
    if (!ok) {
      split_ = false;
      for (auto& piece : pieces_) *piece = Piece{};
      result_ = ReadCocoGroundTruthInOnePass(path_);
      return;
    }
    GtMembers m;
    m.has_annotations = true;
    for (auto& piece : pieces_) {
      if (piece->kind == Piece::kAnnotations) {
        m.zero_id_annotations += piece->zero_ids;
        m.annotation_runs.push_back(std::move(piece->elements));
        continue;
      }
      GtMembers& part = piece->members;
      m.has_images = m.has_images || part.has_images;
      m.has_categories = m.has_categories || part.has_categories;
      if (part.has_images) m.images = std::move(part.images);
      if (part.has_categories) m.categories = std::move(part.categories);
    }
    result_ = AssembleGt(path_, std::move(m), [&](const JsonPath& where, const std::string& what) {
      file_->CheckUnchanged();
      throw InputError(path_, where.ToString(), what);
    });
  } catch (...) {
    error_ = std::current_exception();
  }
}

GroundTruthSet CocoGroundTruthParse::Take() {
  while (ParseNext()) {
  }
  if (error_) std::rethrow_exception(error_);
  if (!result_) throw std::logic_error("CocoGroundTruthParse::Take: the parts are still being read");
  GroundTruthSet out = std::move(*result_);
  result_.reset();
  return out;
}

}  // namespace avdet
