#include "avdet/io/voc_reader.h"

#include <pugixml.hpp>
#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "avdet/core/error.h"
#include "avdet/io/categories.h"
#include "avdet/io/json_text.h"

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
    // As a fragment, so that text after the root element is kept as a node
    // (and refused below) rather than dropped.
    const pugi::xml_parse_result result =
        doc_.load_buffer(text_.data(), text_.size(), pugi::parse_default | pugi::parse_fragment);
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
    if (!root) {
      throw InputError(path, "line 1",
                       "malformed XML: No document element found; expected a Pascal VOC <annotation> root element");
    }
    file.Fail(root, "expected a Pascal VOC <annotation> root element, found <" +
                        PrintableText(std::string_view(root.name()).substr(0, 60)) + ">");
  }
  // One root element and nothing but comments and declarations around it: a
  // second <annotation> (or text after </annotation>) is not read as if absent.
  bool seen_root = false;
  for (const pugi::xml_node node : file.doc().children()) {
    if (node.type() == pugi::node_element && !seen_root && node == annotation) {
      seen_root = true;
    } else if (node.type() == pugi::node_element) {
      file.Fail(node, "a second root element <" + PrintableText(std::string_view(node.name()).substr(0, 60)) +
                          ">" + (seen_root ? " after </annotation>" : " before <annotation>") +
                          "; a VOC file holds one <annotation>");
    } else if (node.type() == pugi::node_pcdata || node.type() == pugi::node_cdata) {
      // Placed and quoted from its first character that is not a space.
      const std::string_view text = node.value();
      const size_t first = std::min(text.find_first_not_of(" \t\r\n"), text.size());
      const ptrdiff_t offset = node.offset_debug();
      throw InputError(path, offset < 0 ? std::string() : file.Line(static_cast<size_t>(offset) + first),
                       "text outside the root element (\"" + PrintableText(text.substr(first, 40)) +
                           "\"); a VOC file holds one <annotation> and nothing else");
    }
  }
  VocImage image;
  image.info.key = key;
  image.info.scene = SceneOfKey(key);
  if (const pugi::xml_node size = annotation.child("size")) {
    image.info.width = file.Dimension(file.Child(size, "width"));
    image.info.height = file.Dimension(file.Child(size, "height"));
  }
  for (const pugi::xml_node object : annotation.children("object")) {
    const pugi::xml_node name_node = file.Child(object, "name");
    std::string name = name_node.child_value();
    if (!IsUtf8(name)) {
      // Class names go into JSON outputs; a Latin-1 file declares its encoding.
      file.Fail(name_node, "<name> is not UTF-8 text (\"" + PrintableText(std::string_view(name).substr(0, 60)) +
                               "\"): save the file as UTF-8, or declare its encoding "
                               "(<?xml version=\"1.0\" encoding=\"ISO-8859-1\"?>)");
    }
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

namespace {

namespace fs = std::filesystem;

// The .xml files below `dir` (key, path), their keys `prefix` + the path
// below `dir` as listed (a linked file or folder keeps its own name, never
// its target's). Linked folders are read like others; `ancestors` holds the
// folders (device, inode) on the way down, so that a link back to one of
// them is refused as a loop rather than read forever. A link to nothing is
// refused too: it may have been a scene folder.
void ListVocFiles(const fs::path& dir, const std::string& prefix, std::vector<std::pair<dev_t, ino_t>>* ancestors,
                  std::vector<std::pair<std::string, fs::path>>* files) {
  std::error_code ec;
  std::vector<fs::path> entries;
  for (auto it = fs::directory_iterator(dir, ec); !ec && it != fs::directory_iterator(); it.increment(ec)) {
    entries.push_back(it->path());
  }
  if (ec) throw InputError(dir.string(), "", "cannot list directory: " + ec.message());
  std::sort(entries.begin(), entries.end());
  for (const fs::path& path : entries) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) {
      const int error = errno;
      struct stat link {};
      if (::lstat(path.c_str(), &link) == 0 && S_ISLNK(link.st_mode)) {
        std::error_code read_ec;
        const fs::path target = fs::read_symlink(path, read_ec);
        throw InputError(path.string(), "",
                         "a symbolic link to nothing (" + PrintableText(target.string()) +
                             "); it may have been a folder of annotations: fix or remove it");
      }
      throw InputError(path.string(), "", std::string("cannot read: ") + std::strerror(error));
    }
    const std::string name = path.filename().string();
    const bool xml = S_ISREG(st.st_mode) && path.extension() == ".xml";
    if ((xml || S_ISDIR(st.st_mode)) && !IsUtf8(name)) {
      // Image keys and scene names go into JSON outputs.
      throw InputError(PrintableText(path.string()), "",
                       "the name is not UTF-8 text, and an image key or scene name must be: rename it");
    }
    if (S_ISDIR(st.st_mode)) {
      for (const auto& [device, inode] : *ancestors) {
        if (device == st.st_dev && inode == st.st_ino) {
          throw InputError(path.string(), "",
                           "a symbolic link loop: this folder is one of the folders that hold it");
        }
      }
      ancestors->emplace_back(st.st_dev, st.st_ino);
      ListVocFiles(path, prefix + name + "/", ancestors, files);
      ancestors->pop_back();
    } else if (xml) {
      files->emplace_back(prefix + path.stem().string(), path);
    }
  }
}

}  // namespace

GroundTruthSet ReadVocDirectory(const std::string& root) {
  std::error_code ec;
  if (!fs::is_directory(root, ec)) throw InputError(root, "", "expected a directory of VOC XML files");
  std::vector<std::pair<std::string, fs::path>> files;  // key, path
  struct stat st {};
  if (::stat(root.c_str(), &st) != 0) throw InputError(root, "", std::string("cannot read: ") + std::strerror(errno));
  std::vector<std::pair<dev_t, ino_t>> ancestors{{st.st_dev, st.st_ino}};
  ListVocFiles(fs::path(root), "", &ancestors, &files);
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
