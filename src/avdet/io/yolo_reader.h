// YOLO labels in the Ultralytics layout (ground truth), YOLO names files,
// and the prediction text files `yolo predict save_txt=True save_conf=True`
// writes.
//
// Label files (ReadYoloLabels): `labels_dir` holds one `<stem>.txt` per
// image (not recursive; a `classes.txt` there is not a label file), one
// object a line:
//   class cx cy w h
// fields separated by spaces or tabs; `class` a non-negative integer
// (decimal digits only, below kMaxYoloClasses), the rest numbers (as
// std::from_chars reads them, a leading '+' allowed) normalised by the
// image's own width W and height H: finite, in [0, 1] (up to 1e-9 past either
// end is accepted as rounding), w and h not negative. The box centre may lie
// anywhere in the image and the box may run past its edges, as Ultralytics
// allows. Lines holding only whitespace are skipped, a CR before each LF is
// accepted, and an empty file is an image without objects. A different
// field count (e.g. a segmentation polygon) is an error. In pixels:
//   x = (cx - w/2)·W, y = (cy - h/2)·H, w = w·W, h = h·H.
// Each object becomes a Detection with label = class, score 1, area -1.
//
// Images: the image of `<stem>.txt` is `<stem>.jpg`, `.jpeg` or `.png`
// (extension in any case) in the images directory, by default the
// Ultralytics pairing: labels_dir with its LAST path component named
// `labels` replaced by `images` (data/labels/test -> data/images/test).
// Its width and height come from its header (io/image_size.h: EXIF
// orientations 5-8 swap them). A label file without its image, or with two
// (a.jpg and a.png), is an error. An image without a label file is an
// image without objects, as Ultralytics counts it.
//
// The set: source kYolo, path = labels_dir, one image per label file keyed
// by its stem (scene "", no id), sorted by the byte order of the keys;
// class_names = the names file's names, or without one the indices "0",
// "1", ... up to the largest class seen. When a label file repeats a row
// (equal as float32, which is how Ultralytics compares rows, and keeps one
// of each), a note says so; avdet keeps every row.
//
// Names (ReadYoloNames): by extension, .yaml or .yml (any case) is an
// Ultralytics data.yaml, read as PyYAML's safe_load reads it (libyaml's
// parser and PyYAML's rules: io/data_yaml.h, which lists what it refuses):
// `names:` is a list (entry k = class k) or a map {index: name} holding
// exactly the indices 0..n-1 (a gap, a duplicate or a non-integer index is
// an error naming what is missing); a plain name is Python's str() of its
// YAML 1.1 value (1.50 is "1.5", yes "True"); an `nc:` must equal the
// number of names. Any other file is a
// classes.txt: line k = class k, a UTF-8 BOM, a CR before each LF and
// whitespace around names dropped, trailing empty lines ignored; an empty
// line before the last name is an error. No names at all is an error.
//
// Predictions (ReadYoloPredictionDirectory): every `<stem>.txt` in `dir`
// (not recursive, `classes.txt` left out), lines
//   class cx cy w h conf
// with the checks above and conf finite in [0, 1] (plus the same 1e-9);
// the confidence is required (save_conf=True), so five fields are an error.
// Rows come back as written, normalised; files in the byte order of their
// stems, rows in file order. A directory without any file gives no rows
// (Ultralytics writes no file for an image without detections).
//
// Every error is an InputError naming the file, "line N" where there is one,
// and what was expected. Regular files are read with open/fstat/read;
// anything else goes through OpenInputFile (io/input_file.h), which refuses
// directories and other non-regular files with its message; no file is read
// past kMaxYoloTextFileBytes. A directory's files are read on up to 8
// threads (one per core), and when several are bad the error is the one a
// reading in order would meet first.
#pragma once

#include <string>
#include <vector>

#include "avdet/core/dataset.h"

namespace avdet {

// Class indices must be below this (names files hold at most this many).
inline constexpr int kMaxYoloClasses = 100000;
// The largest label, prediction or names file read, in bytes.
inline constexpr long long kMaxYoloTextFileBytes = 64LL << 20;

// The class names of a data.yaml or a classes.txt, by class index.
std::vector<std::string> ReadYoloNames(const std::string& path);

// The images directory Ultralytics pairs with `labels_dir`: its last path
// component named "labels" replaced by "images". Throws InputError naming
// `labels_dir` when no component is named "labels".
std::string YoloImagesDir(const std::string& labels_dir);

struct YoloReadOptions {
  // The directory holding the images; empty: YoloImagesDir(labels_dir), the
  // Ultralytics convention.
  std::string images_dir;
  // A data.yaml or classes.txt (ReadYoloNames); empty: the class names are
  // the indices "0", "1", ... up to the largest class in the labels, and no
  // class index is refused for want of a name.
  std::string names_path;
};

// Throws InputError when labels_dir is not a directory or holds no label
// file, and for every fault described above.
GroundTruthSet ReadYoloLabels(const std::string& labels_dir, const YoloReadOptions& options = {});

// One row of a YOLO prediction file, as written (normalised to [0, 1]).
struct YoloPrediction {
  std::string stem;     // the file's name without ".txt"
  int class_index = 0;  // >= 0, below kMaxYoloClasses
  double cx = 0.0, cy = 0.0, w = 0.0, h = 0.0;
  double conf = 0.0;
  int line = 0;  // 1-based line in the file
};

// The rows of every prediction file in `dir`; `files_read`, when not null,
// receives the paths read, in the same (stem) order. Throws InputError when
// `dir` is not a directory, and for a malformed line.
std::vector<YoloPrediction> ReadYoloPredictionDirectory(const std::string& dir,
                                                        std::vector<std::string>* files_read = nullptr);

}  // namespace avdet
