#include "avdet/io/voc_reader.h"

#include <pugixml.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "avdet/core/error.h"
#include "avdet/io/categories.h"

namespace avdet {
namespace {

class XmlFile {
 public:
  XmlFile(std::string path) : path_(std::move(path)) {
    std::ifstream in(path_, std::ios::binary);
    if (!in) throw InputError(path_, "", "cannot open file");
    std::ostringstream ss;
    ss << in.rdbuf();
    text_ = ss.str();
    const pugi::xml_parse_result result = doc_.load_buffer(text_.data(), text_.size());
    if (!result) {
      throw InputError(path_, Line(static_cast<size_t>(result.offset)),
                       std::string("malformed XML: ") + result.description());
    }
  }

  const pugi::xml_document& doc() const { return doc_; }

  std::string Line(size_t offset) const {
    offset = std::min(offset, text_.size());
    return "line " + std::to_string(1 + std::count(text_.begin(), text_.begin() + offset, '\n'));
  }
  std::string LineOf(const pugi::xml_node& node) const {
    const ptrdiff_t offset = node.offset_debug();
    return offset < 0 ? std::string() : Line(static_cast<size_t>(offset));
  }

  [[noreturn]] void Fail(const pugi::xml_node& node, const std::string& what) const {
    throw InputError(path_, LineOf(node), what);
  }

  pugi::xml_node Child(const pugi::xml_node& parent, const char* name) const {
    const pugi::xml_node child = parent.child(name);
    if (!child) Fail(parent, "<" + PrintableText(parent.name()) + "> has no <" + name + ">");
    return child;
  }

  double Number(const pugi::xml_node& node) const {
    std::string text = node.child_value();
    const auto first = text.find_first_not_of(" \t\r\n");
    const auto last = text.find_last_not_of(" \t\r\n");
    text = first == std::string::npos ? "" : text.substr(first, last - first + 1);
    double value = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(value)) {
      Fail(node, std::string("<") + node.name() + "> must hold a finite number, found \"" +
                     PrintableText(text.substr(0, 60)) + "\"");
    }
    return value;
  }

  // An image dimension: whole pixels, 0 (unknown) to kMaxImageSide.
  int Dimension(const pugi::xml_node& node) const {
    const double value = Number(node);
    if (value < 0 || value > kMaxImageSide || value != std::floor(value)) {
      Fail(node, std::string("<") + node.name() + "> must be a whole number of pixels from 0 to " +
                     std::to_string(kMaxImageSide) + ", found " + PrintableText(node.child_value()));
    }
    return static_cast<int>(value);
  }

 private:
  std::string path_;
  std::string text_;
  pugi::xml_document doc_;
};

}  // namespace

VocImage ReadVocFile(const std::string& path, const std::string& key) {
  const XmlFile file(path);
  const pugi::xml_node annotation = file.doc().child("annotation");
  if (!annotation) {
    const pugi::xml_node root = file.doc().document_element();
    if (!root) throw InputError(path, "line 1", "expected a Pascal VOC <annotation> root element");
    file.Fail(root, "expected a Pascal VOC <annotation> root element, found <" +
                        PrintableText(std::string_view(root.name()).substr(0, 60)) + ">");
  }
  VocImage image;
  image.info.key = key;
  image.info.scene = SceneOfKey(key);
  if (const pugi::xml_node size = annotation.child("size")) {
    image.info.width = file.Dimension(file.Child(size, "width"));
    image.info.height = file.Dimension(file.Child(size, "height"));
  }
  for (const pugi::xml_node object : annotation.children("object")) {
    std::string name = file.Child(object, "name").child_value();
    Detection d;
    if (const pugi::xml_node difficult = object.child("difficult")) {
      const double value = file.Number(difficult);
      if (value != 0 && value != 1) file.Fail(difficult, "<difficult> must be 0 or 1");
      d.ignore = value == 1;
    }
    const pugi::xml_node bndbox = file.Child(object, "bndbox");
    const double x_min = file.Number(file.Child(bndbox, "xmin"));
    const double y_min = file.Number(file.Child(bndbox, "ymin"));
    const double x_max = file.Number(file.Child(bndbox, "xmax"));
    const double y_max = file.Number(file.Child(bndbox, "ymax"));
    for (const char* corner : {"xmin", "ymin", "xmax", "ymax"}) {
      const pugi::xml_node node = bndbox.child(corner);
      if (std::fabs(file.Number(node)) > kMaxCoordinate) {
        file.Fail(node, std::string("<") + corner + "> must lie within +-1e9 pixels, found " +
                            PrintableText(std::string_view(node.child_value()).substr(0, 40)));
      }
    }
    if (x_max < x_min) {
      file.Fail(bndbox, "<xmax> (" + std::to_string(x_max) + ") is less than <xmin> (" +
                            std::to_string(x_min) + ")");
    }
    if (y_max < y_min) {
      file.Fail(bndbox, "<ymax> (" + std::to_string(y_max) + ") is less than <ymin> (" +
                            std::to_string(y_min) + ")");
    }
    d.box = Box::FromCorners(x_min, y_min, x_max, y_max);
    image.boxes.push_back(d);
    image.names.push_back(std::move(name));
  }
  return image;
}

GroundTruthSet ReadVocDirectory(const std::string& root) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(root, ec)) throw InputError(root, "", "expected a directory of VOC XML files");
  std::vector<std::pair<std::string, fs::path>> files;  // key, path
  for (auto it = fs::recursive_directory_iterator(root, ec); !ec && it != fs::end(it);
       it.increment(ec)) {
    if (!it->is_regular_file() || it->path().extension() != ".xml") continue;
    fs::path relative = fs::relative(it->path(), root);
    relative.replace_extension();
    files.emplace_back(relative.generic_string(), it->path());
  }
  if (ec) throw InputError(root, "", "cannot list directory: " + ec.message());
  if (files.empty()) throw InputError(root, "", "no .xml annotation file found");
  std::sort(files.begin(), files.end());

  std::vector<ImageInfo> images;
  std::vector<std::vector<Detection>> boxes;
  CategoryLabels labels;  // by <name>, in the order first met
  for (const auto& [key, path] : files) {
    VocImage image = ReadVocFile(path.string(), key);
    for (size_t k = 0; k < image.boxes.size(); ++k) image.boxes[k].label = labels.ForName(image.names[k]);
    images.push_back(std::move(image.info));
    boxes.push_back(std::move(image.boxes));
  }
  GroundTruthSet gt;
  gt.class_names = std::move(labels.class_names());
  gt.source = GroundTruthSource::kVoc;
  gt.path = root;
  gt.Assign(std::move(images), boxes);
  return gt;
}

}  // namespace avdet
