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
#include "avdet/io/coco_json.h"
#include "avdet/io/image_keys.h"
#include "avdet/io/json_input.h"
#include "avdet/io/mapped_file.h"

namespace avdet {
namespace {

namespace od = simdjson::ondemand;
using coco_json::ForEachElement;
using coco_json::ForEachMember;
using coco_json::ReadCocoBox;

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
  // Cuts about chunk_bytes apart, each checked by the chunks' parses.
  const std::vector<size_t> cuts =
      coco_json::CutArray(file_.get(), 0, text.size(), std::max<size_t>(chunk_bytes, 4096), &overwritten_);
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
