#include "avdet/io/voc_writer.h"

#include <pugixml.hpp>

#include <cmath>
#include <sstream>

#include "avdet/io/atomic_file.h"

namespace avdet {

std::string VocXml(const VocAnnotation& a) {
  pugi::xml_document doc;
  pugi::xml_node root = doc.append_child("annotation");
  root.append_child("folder").text().set(a.folder.c_str());
  root.append_child("filename").text().set(a.filename.c_str());
  root.append_child("path").text().set(a.path.c_str());
  root.append_child("source").append_child("database").text().set("Unknown");
  pugi::xml_node size = root.append_child("size");
  size.append_child("width").text().set(a.width);
  size.append_child("height").text().set(a.height);
  size.append_child("depth").text().set(a.depth);
  root.append_child("segmented").text().set(0);
  for (const VocObject& o : a.objects) {
    pugi::xml_node object = root.append_child("object");
    object.append_child("name").text().set(o.name.c_str());
    object.append_child("pose").text().set("Unspecified");
    object.append_child("truncated").text().set(o.truncated ? 1 : 0);
    object.append_child("difficult").text().set(o.difficult ? 1 : 0);
    pugi::xml_node bndbox = object.append_child("bndbox");
    bndbox.append_child("xmin").text().set(static_cast<long long>(std::lround(o.box.x)));
    bndbox.append_child("ymin").text().set(static_cast<long long>(std::lround(o.box.y)));
    bndbox.append_child("xmax").text().set(static_cast<long long>(std::lround(o.box.Right())));
    bndbox.append_child("ymax").text().set(static_cast<long long>(std::lround(o.box.Bottom())));
  }
  std::ostringstream out;
  doc.save(out, "\t", pugi::format_default | pugi::format_no_declaration);
  return out.str();
}

void WriteVocFile(const std::string& path, const VocAnnotation& annotation) {
  WriteFileAtomically(path, VocXml(annotation));
}

}  // namespace avdet
