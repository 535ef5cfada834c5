#include "avdet/io/categories.h"

#include <algorithm>

#include "avdet/core/error.h"
#include "avdet/io/json_document.h"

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

int32_t CategoryLabels::ForName(std::string_view name) {
  const auto [it, inserted] = by_name_.emplace(std::string(name), static_cast<int32_t>(class_names_.size()));
  if (inserted) class_names_.emplace_back(name);
  return it->second;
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
  names.categories = gt.coco_categories;
  return names;
}

CategoryNames PredCategoriesFromSpec(std::string_view spec, const GroundTruthSet& gt) {
  if (spec.empty()) spec = gt.source == GroundTruthSource::kCoco ? "gt" : "coco";
  if (spec == "gt") return GroundTruthCategories(gt);
  if (spec == "coco") return CocoDetectionCategories();
  if (spec == "coco80") return Coco80Categories();
  return ReadCategoriesFile(std::string(spec));
}

}  // namespace avdet
