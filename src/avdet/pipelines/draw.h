// The draw job (`avdet draw`): the paper's qualitative figure (Fig. 5), a
// grid of images with what a detector did on each.
//
// Each cell is one ground-truth image, read from `images_dir` as the file
// the key names there (<images_dir>/<key>.{jpg,jpeg,png,bmp,tif,tiff},
// inside the folder by PathInside, io/image_keys.h), scaled to `cell_width`:
//   - the heatmap of the key (<heatmaps_dir>/<key>.{npy,png,tiff,tif}, as
//     `avdet baseline heatmap` reads it), when heatmaps are given, scaled to
//     the image, colour-coded (JET, values clamped to [0, 1]) and blended
//     over it with `heatmap_alpha`;
//   - static vehicles (the `static_path` ground truth: never scored) dashed
//     light blue;
//   - the ground truth in blue; each box that no prediction matched
//     labelled "missed" (or "unmatched" when a localisation or
//     classification error points at it, metrics/errors.h);
//   - the predictions with score >= `min_score` in green, the score beside,
//     each false positive also labelled with its error type
//     ("background", "localisation", "duplicate", "static", ...);
//   - the key as a caption below the image.
// Labels are placed where they overlap no earlier label of the cell (the
// highest-scored predictions first, then the ground truth): above the box,
// below it, inside its top, else stacked above.
// The types are the error breakdown's (metrics/errors.h, class-agnostic: one
// class, IoU thresholds `foreground_iou` and `background_iou`), computed over
// the drawn images (each image's types depend on that image alone).
//
// Which images: `keys` in the order given (each found as a results file's
// string key finds its image: exact, without its extension, or a stem only
// one image has; io/image_keys.h), or the `worst` images of split
// `split` (of `splits_path`, or "full" without one) that lose the most AP
// (ApLostPerImage; ties by image order), most first. The grid has `cols`
// columns, row after row.
//
// Outputs by extension: .png (the figure, OpenCV) and .svg (a small XML
// text: each cell's image, heatmap blended, embedded as a base64 PNG
// <image>, then one <rect> per drawn box, in image coordinates of the
// figure, and <text> labels and captions; no other <rect>). Each is written
// atomically and never over an input.
//
// Bounds: at most kMaxDrawCells cells; every image and the figure at most
// kMaxImagePixels (core/dataset.h), checked before they are allocated.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "avdet/core/box.h"
#include "avdet/io/ground_truth_reader.h"
#include "avdet/metrics/errors.h"

namespace avdet {

// The most cells a figure may have.
inline constexpr int kMaxDrawCells = 256;

struct DrawOptions {
  // Ground truth, as `avdet score` reads it (ground_truth_reader.h).
  std::string gt_path;
  GroundTruthReadOptions gt_read;
  // Predictions: COCO results JSON, or a directory of YOLO prediction files.
  std::string pred_path;
  // Heatmaps folder; empty: none drawn.
  std::string heatmaps_dir;
  // Static vehicles: ground truth (COCO, VOC or YOLO) of the same images;
  // empty: none.
  std::string static_path;
  // The folder the image keys name files in.
  std::string images_dir;
  // The images drawn: these keys, or (worst > 0) the worst of `split`.
  std::vector<std::string> keys;
  int worst = 0;                // 1..kMaxDrawCells
  std::string split;            // with worst: the split's name
  std::string splits_path;      // splits file; empty: the one split "full"
  int cols = 2;                 // columns of the grid, >= 1
  int cell_width = 800;         // pixels of each cell's image, 64..4096
  double heatmap_alpha = 0.45;  // the heatmap's weight over the image, [0, 1]
  double min_score = 0.0;       // predictions drawn: score >= this
  double foreground_iou = 0.1;  // the breakdown's t_f, (0, 1]
  double background_iou = 0.05; // its t_b, [0, t_f]
  int max_dets = 100;           // predictions per image taken, highest first; 0: all
  // Output files, .png or .svg (at least one, none twice).
  std::vector<std::string> out;

  bool IsValid(std::string* error) const;
  // The files and folders read, for RefuseOutputOverInput.
  std::vector<std::string> Inputs() const;
};

// What a drawn box is.
enum class DrawnKind : uint8_t { kPrediction, kGroundTruth, kStatic };

struct DrawnBox {
  DrawnKind kind = DrawnKind::kPrediction;
  Box box;                     // in the figure's pixels
  double score = 1.0;          // predictions
  ErrorType type = ErrorType::kNone;
  std::string label;           // the text beside it ("" for none)
  double label_x = 0, label_y = 0;  // where it starts: left end of its baseline, figure pixels
};

struct DrawnCell {
  std::string key;
  int x = 0, y = 0;            // the image's top-left corner in the figure
  int width = 0, height = 0;   // the image's size in the figure
  double scale = 1.0;          // figure pixels per image pixel
  double ap_lost = 0.0;        // with worst: the image's AP lost
  std::vector<DrawnBox> boxes; // in drawing order: static, ground truth, predictions
};

struct DrawResult {
  int width = 0, height = 0;   // the figure
  std::vector<DrawnCell> cells;
  std::vector<std::string> written;  // the output files, in `out` order
};

// Runs the job; throws InputError for bad inputs and std::invalid_argument
// for invalid options, before anything is written.
DrawResult RunDraw(const DrawOptions& options);

}  // namespace avdet
