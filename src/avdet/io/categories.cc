#include "avdet/io/categories.h"

#include <algorithm>
#include <unordered_map>

#include "avdet/core/error.h"
#include "avdet/io/json_document.h"
#include "avdet/io/yolo_reader.h"

namespace avdet {
namespace {

// COCO 2017 detection categories: id, name.
constexpr std::pair<int, const char*> kCoco[] = {
    {1, "person"},         {2, "bicycle"},       {3, "car"},           {4, "motorcycle"},
    {5, "airplane"},       {6, "bus"},           {7, "train"},         {8, "truck"},
    {9, "boat"},           {10, "traffic light"}, {11, "fire hydrant"}, {13, "stop sign"},
    {14, "parking meter"}, {15, "bench"},        {16, "bird"},         {17, "cat"},
    {18, "dog"},           {19, "horse"},        {20, "sheep"},        {21, "cow"},
    {22, "elephant"},      {23, "bear"},         {24, "zebra"},        {25, "giraffe"},
    {27, "backpack"},      {28, "umbrella"},     {31, "handbag"},      {32, "tie"},
    {33, "suitcase"},      {34, "frisbee"},      {35, "skis"},         {36, "snowboard"},
    {37, "sports ball"},   {38, "kite"},         {39, "baseball bat"}, {40, "baseball glove"},
    {41, "skateboard"},    {42, "surfboard"},    {43, "tennis racket"}, {44, "bottle"},
    {46, "wine glass"},    {47, "cup"},          {48, "fork"},         {49, "knife"},
    {50, "spoon"},         {51, "bowl"},         {52, "banana"},       {53, "apple"},
    {54, "sandwich"},      {55, "orange"},       {56, "broccoli"},     {57, "carrot"},
    {58, "hot dog"},       {59, "pizza"},        {60, "donut"},        {61, "cake"},
    {62, "chair"},         {63, "couch"},        {64, "potted plant"}, {65, "bed"},
    {67, "dining table"},  {70, "toilet"},       {72, "tv"},           {73, "laptop"},
    {74, "mouse"},         {75, "remote"},       {76, "keyboard"},     {77, "cell phone"},
    {78, "microwave"},     {79, "oven"},         {80, "toaster"},      {81, "sink"},
    {82, "refrigerator"},  {84, "book"},         {85, "clock"},        {86, "vase"},
    {87, "scissors"},      {88, "teddy bear"},   {89, "hair drier"},   {90, "toothbrush"},
};

}  // namespace

std::optional<std::string_view> CategoryNames::NameOf(int64_t id) const {
  for (const auto& [cid, name] : categories) {
    if (cid == id) return std::string_view(name);
  }
  return std::nullopt;
}

std::string CategoryNames::ListIds(size_t limit) const {
  std::string out;
  for (size_t i = 0; i < categories.size(); ++i) {
    if (i == limit) return out + ", ...";
    if (i) out += ", ";
    out += std::to_string(categories[i].first);
  }
  return out;
}

std::optional<int32_t> CategoryLabels::ForId(int64_t id) {
  if (const auto it = by_id_.find(id); it != by_id_.end()) return it->second;
  int32_t label = kNoLabel;
  if (names_) {
    const auto name = names_->NameOf(id);
    if (!name) return std::nullopt;
    label = ForName(*name);
  }
  by_id_.emplace(id, label);
  return label;
}

std::vector<int64_t> CategoryLabels::KnownIds() const {
  std::vector<int64_t> ids;
  ids.reserve(by_id_.size());
  for (const auto& entry : by_id_) ids.push_back(entry.first);
  return ids;
}

int32_t CategoryLabels::ForName(std::string_view name) {
  const auto [it, inserted] = by_name_.emplace(std::string(name), static_cast<int32_t>(class_names_.size()));
  if (inserted) class_names_.emplace_back(name);
  return it->second;
}

std::optional<SharedCategoryName> FindSharedCategoryName(
    const std::vector<std::pair<int64_t, std::string>>& categories) {
  std::unordered_map<std::string_view, int64_t> first;
  for (const auto& [id, name] : categories) {
    const auto [it, inserted] = first.emplace(name, id);
    if (!inserted) return SharedCategoryName{name, it->second, id};
  }
  return std::nullopt;
}

std::vector<std::string> CocoClassNames(const std::vector<std::pair<int64_t, std::string>>& categories) {
  std::unordered_map<std::string_view, size_t> count;
  for (const auto& entry : categories) ++count[entry.second];
  std::vector<std::string> out;
  out.reserve(categories.size());
  for (const auto& [id, name] : categories) {
    out.push_back(count[name] > 1 ? name + " (id " + std::to_string(id) + ")" : name);
  }
  return out;
}

const CategoryNames& CocoDetectionCategories() {
  static const CategoryNames names = [] {
    CategoryNames n;
    n.description = "the COCO detection category ids (1..90)";
    n.spec = "coco";
    for (const auto& [id, name] : kCoco) n.categories.emplace_back(id, name);
    return n;
  }();
  return names;
}

const CategoryNames& Coco80Categories() {
  static const CategoryNames names = [] {
    CategoryNames n;
    n.description = "the contiguous COCO class indices (0..79)";
    n.spec = "coco80";
    int64_t index = 0;
    for (const auto& entry : kCoco) n.categories.emplace_back(index++, entry.second);
    return n;
  }();
  return names;
}

CategoryNames ReadCategoriesFile(const std::string& path) {
  const nlohmann::ordered_json doc = ReadJsonDocument(path, "a COCO categories list");
  const nlohmann::ordered_json* list = &doc;
  std::string where = "$";
  if (doc.is_object()) {
    const auto it = doc.find("categories");
    if (it == doc.end()) throw InputError(path, "$", "expected a \"categories\" member or a list of {id, name}");
    list = &*it;
    where = "categories";
  }
  if (!list->is_array()) throw InputError(path, where, "expected a list of {\"id\": int, \"name\": str}");
  CategoryNames names;
  names.description = "the categories of " + path;
  names.spec = path;
  for (size_t i = 0; i < list->size(); ++i) {
    const auto& c = (*list)[i];
    const std::string at = (where == "$" ? "" : where) + "[" + std::to_string(i) + "]";
    if (!c.is_object()) throw InputError(path, at, "expected {\"id\": int, \"name\": str}");
    const auto id = c.find("id");
    if (id == c.end() || !id->is_number_integer()) throw InputError(path, at + ".id", "expected an integer id");
    const auto name = c.find("name");
    if (name == c.end() || !name->is_string()) throw InputError(path, at + ".name", "expected a string name");
    if (name->get_ref<const std::string&>().empty()) throw InputError(path, at + ".name", "expected a name, found \"\"");
    if (names.NameOf(id->get<int64_t>())) {
      throw InputError(path, at + ".id", "duplicated category id " + std::to_string(id->get<int64_t>()));
    }
    names.categories.emplace_back(id->get<int64_t>(), name->get<std::string>());
  }
  if (names.categories.empty()) throw InputError(path, where, "expected at least one category");
  return names;
}

CategoryNames GroundTruthCategories(const GroundTruthSet& gt) {
  if (gt.coco_categories.empty()) {
    throw InputError(gt.path, "categories",
                     "the ground truth lists no categories to name prediction category ids by; pass "
                     "--pred-categories coco, coco80 or a categories file");
  }
  CategoryNames names;
  names.description = "the ground truth's categories (" + gt.path + ")";
  names.spec = "gt";
  const std::vector<std::string> class_names = CocoClassNames(gt.coco_categories);
  names.categories.reserve(class_names.size());
  for (size_t k = 0; k < class_names.size(); ++k) names.categories.emplace_back(gt.coco_categories[k].first, class_names[k]);
  return names;
}

CategoryNames ClassIndexCategories(const std::vector<std::string>& names, int64_t first_id, std::string spec,
                                   std::string names_source) {
  CategoryNames n;
  n.description = std::string(first_id == 1 ? "the 1-based" : "the 0-based") + " class indices (" + spec +
                  ") into the " + std::to_string(names.size()) + " names of " + names_source;
  n.spec = std::move(spec);
  n.categories.reserve(names.size());
  for (size_t k = 0; k < names.size(); ++k) n.categories.emplace_back(static_cast<int64_t>(k) + first_id, names[k]);
  return n;
}

std::string DefaultPredCategorySpec(const GroundTruthSet& gt, PredictionFileKind kind) {
  const bool yolo = gt.source == GroundTruthSource::kYolo;
  if (kind == PredictionFileKind::kYoloFiles) return yolo ? "yolov5" : "coco80";
  if (gt.source == GroundTruthSource::kCoco) return "gt";
  return yolo ? "ultralytics" : "coco";
}

namespace {

// "ultralytics" or "yolov5", with or without ":FILE"; nullopt otherwise.
struct ClassIndexSpec {
  int64_t first_id = 0;
  std::string name;   // "ultralytics" or "yolov5"
  std::string names;  // the file, empty: the ground truth's YOLO names
};

std::optional<ClassIndexSpec> ParseClassIndexSpec(std::string_view spec) {
  for (const auto& [name, first] : {std::pair<std::string_view, int64_t>{"ultralytics", 1}, {"yolov5", 0}}) {
    if (spec == name) return ClassIndexSpec{first, std::string(name), ""};
    if (spec.size() > name.size() + 1 && spec.substr(0, name.size()) == name && spec[name.size()] == ':') {
      return ClassIndexSpec{first, std::string(name), std::string(spec.substr(name.size() + 1))};
    }
  }
  return std::nullopt;
}

CategoryNames ClassIndexFromSpec(const ClassIndexSpec& s, const GroundTruthSet& gt) {
  if (!s.names.empty()) return ClassIndexCategories(ReadYoloNames(s.names), s.first_id, s.name + ":" + s.names, s.names);
  if (gt.source != GroundTruthSource::kYolo) {
    throw InputError(gt.path, "",
                     "--pred-categories " + s.name + " reads ids as class indices into YOLO names, and this ground "
                     "truth has none; name them: --pred-categories " + s.name + ":FILE (a data.yaml or classes.txt)");
  }
  return ClassIndexCategories(gt.class_names, s.first_id, s.name, "the YOLO ground truth " + gt.path);
}

}  // namespace

CategoryNames PredCategoriesFromSpec(std::string_view spec, const GroundTruthSet& gt, PredictionFileKind kind) {
  std::string taken(spec);
  if (taken.empty()) taken = DefaultPredCategorySpec(gt, kind);
  if (taken == "gt") return GroundTruthCategories(gt);
  if (const auto shared = FindSharedCategoryName(gt.coco_categories)) {
    const std::string a = std::to_string(shared->first_id), b = std::to_string(shared->second_id);
    throw InputError(gt.path, "categories",
                     "categories " + a + " and " + b + " share the name \"" + PrintableText(shared->name) +
                         "\" and are kept apart as \"" + PrintableText(shared->name) + " (id " + a + ")\" and \"" +
                         PrintableText(shared->name) + " (id " + b + ")\" (pycocotools scores each id); --pred-categories " +
                         taken + " names prediction ids by name, which cannot say which of them a prediction is for: "
                         "use --pred-categories gt (the ground truth's own ids), or give each category its own name");
  }
  if (taken == "coco") return CocoDetectionCategories();
  if (taken == "coco80") return Coco80Categories();
  if (const auto s = ParseClassIndexSpec(taken)) return ClassIndexFromSpec(*s, gt);
  return ReadCategoriesFile(taken);
}

std::vector<CategoryNames> CandidateCategories(const GroundTruthSet& gt, const CategoryNames& taken) {
  std::vector<CategoryNames> out;
  const auto add = [&](CategoryNames n) {
    if (n.spec != taken.spec) out.push_back(std::move(n));
  };
  if (!gt.coco_categories.empty()) add(GroundTruthCategories(gt));
  // Class-index sources on the names at hand: the taken source's file, or
  // the YOLO ground truth's names.
  const std::optional<ClassIndexSpec> taken_index = ParseClassIndexSpec(taken.spec);
  for (const auto& [name, first] : {std::pair<const char*, int64_t>{"ultralytics", 1}, {"yolov5", 0}}) {
    if (taken_index && !taken_index->names.empty()) {
      std::vector<std::string> names;
      for (const auto& entry : taken.categories) names.push_back(entry.second);
      add(ClassIndexCategories(names, first, std::string(name) + ":" + taken_index->names, taken_index->names));
    } else if (gt.source == GroundTruthSource::kYolo) {
      add(ClassIndexCategories(gt.class_names, first, name, "the YOLO ground truth " + gt.path));
    }
  }
  add(CocoDetectionCategories());
  add(Coco80Categories());
  return out;
}

std::string CategoryFitHint(std::vector<int64_t> ids, const std::vector<CategoryNames>& candidates) {
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  if (ids.empty()) return "";
  std::string fit, unfit, first_fit;
  size_t fits = 0;
  for (const CategoryNames& c : candidates) {
    std::optional<int64_t> missing;
    for (const int64_t id : ids) {
      if (!c.NameOf(id)) {
        missing = id;
        break;
      }
    }
    if (!missing) {
      fit += (fit.empty() ? "" : ", ") + c.spec;
      if (fits++ == 0) first_fit = c.spec;
      continue;
    }
    std::string why;
    const std::optional<ClassIndexSpec> index = ParseClassIndexSpec(c.spec);
    if (index && *missing < index->first_id) {
      why = std::to_string(*missing) + " is no " + (index->first_id == 1 ? "1" : "0") + "-based class index";
    } else if (index) {
      why = std::to_string(*missing) + " is past the last of its " + std::to_string(c.categories.size()) +
            " names (id " + std::to_string(static_cast<int64_t>(c.categories.size()) - 1 + index->first_id) + ")";
    } else if (c.spec == "coco") {
      why = std::to_string(*missing) + " is no COCO detection id";
    } else if (c.spec == "coco80") {
      why = std::to_string(*missing) + " is outside 0..79";
    } else {
      why = std::to_string(*missing) + " is not among its ids";
    }
    unfit += (unfit.empty() ? "" : ", ") + std::string("not ") + c.spec + ": " + why;
  }
  std::string out = "the file's " + std::to_string(ids.size()) + " category id" + (ids.size() == 1 ? "" : "s") + " (" +
                    std::to_string(ids.front()) + ".." + std::to_string(ids.back()) + ") ";
  out += fit.empty() ? "fit none of the known sources; pass --pred-categories FILE, a COCO categories list, "
                       "or ultralytics:NAMES / yolov5:NAMES with the model's data.yaml"
                     : "fit: " + fit + " (pass --pred-categories " + first_fit + (fits > 1 ? ", or another of them)" : ")");
  if (!unfit.empty()) out += "; " + unfit;
  return out;
}

}  // namespace avdet
