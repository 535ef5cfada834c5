// Pascal VOC XML annotations, as labelImg writes them.
//
// ReadVocDirectory walks `root` recursively and reads every *.xml file as
// one image: <size><width>/<height> (optional), and each <object> with its
// <name>, <difficult> (optional, 0 or 1) and <bndbox> <xmin> <ymin> <xmax>
// <ymax> (numbers; x_max >= x_min and y_max >= y_min). The image key is the
// file's path relative to `root` without extension, with '/' separators
// ("<scene>/img_<n>_<t>"); its scene is the key's directory.
//
// Coordinates are read as given: a box is (x = xmin, y = ymin,
// w = xmax - xmin, h = ymax - ymin), the same box a COCO file with
// bbox [xmin, ymin, xmax - xmin, ymax - ymin] holds, so both sources give
// identical figures. The VOC devkit's 1-based inclusive pixel convention
// enters only through the voc protocols' +1 IoU (docs/formats.md).
// Difficult objects become ignored ground truth. Every object is kept,
// labelled with its <name>: GroundTruthSet::class_names lists the names in
// the order they first occur (files in key order).
#pragma once

#include <string>
#include <vector>

#include "avdet/core/dataset.h"

namespace avdet {

struct VocImage {
  ImageInfo info;
  std::vector<Detection> boxes;
  std::vector<std::string> names;  // boxes[k]'s <name>
};

// One file; `key` becomes the image key. Boxes have no label (see names).
VocImage ReadVocFile(const std::string& path, const std::string& key);

// A directory tree; images sorted by key. Throws InputError when `root`
// holds no XML file.
GroundTruthSet ReadVocDirectory(const std::string& root);

}  // namespace avdet
