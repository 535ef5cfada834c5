// Pascal VOC XML as labelImg writes it (folder, filename, path, source,
// size, segmented, one <object> per box with name, pose, truncated,
// difficult and integer bndbox corners), written atomically.
#pragma once

#include <string>
#include <vector>

#include "avdet/core/box.h"

namespace avdet {

struct VocObject {
  std::string name = "vehicle";
  Box box;                 // corners are rounded to integers as labelImg stores them
  bool truncated = false;  // cut by the image border
  bool difficult = false;
};

struct VocAnnotation {
  std::string folder;
  std::string filename;  // the image's file name
  std::string path;      // the image's path as recorded
  int width = 0;
  int height = 0;
  int depth = 3;
  std::vector<VocObject> objects;
};

std::string VocXml(const VocAnnotation& annotation);
void WriteVocFile(const std::string& path, const VocAnnotation& annotation);

}  // namespace avdet
