// Ground truth from any of its sources, chosen by what `path` is:
//   a file:      COCO ground-truth JSON (coco_reader.h);
//   a directory: YOLO labels (yolo_reader.h) when it directly holds .txt
//                files and no .xml file, or when a YOLO option is given;
//                otherwise a tree of Pascal VOC XML files (voc_reader.h).
#pragma once

#include <memory>
#include <string>

#include "avdet/core/dataset.h"
#include "avdet/io/coco_reader.h"

namespace avdet {

struct GroundTruthReadOptions {
  // YOLO: the names file (data.yaml or classes.txt); empty: names are the
  // class indices. Giving it marks the directory as YOLO labels.
  std::string yolo_names;
  // YOLO: the images directory; empty: the Ultralytics convention (the
  // last "labels" component of the path replaced by "images").
  std::string images_dir;
};

GroundTruthSet ReadGroundTruth(const std::string& path, const GroundTruthReadOptions& options = {});

// For a path ReadGroundTruth reads as a COCO file: its reading in parts
// (CocoGroundTruthParse, coco_reader.h), for several threads; nullptr for a
// directory. Throws ReadGroundTruth's error for a path it refuses.
std::unique_ptr<CocoGroundTruthParse> StartCocoGroundTruthParse(const std::string& path,
                                                                const GroundTruthReadOptions& options = {});

// True when `path` is a directory that ReadGroundTruth reads as YOLO labels.
bool IsYoloLabelDirectory(const std::string& path, const GroundTruthReadOptions& options = {});

}  // namespace avdet
