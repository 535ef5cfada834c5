// Experiment manifests of `avdet tables` (report/paper_tables.h builds the
// tables from them).
//
// Manifest (JSON; paths relative to the manifest's directory):
//   {"ground_truth": "test/",            VOC directory or COCO JSON
//    "splits": "splits.json",            optional; default: one split "full"
//    "table": "teacher" | "student",     which published table to compare with
//    "columns": {"splits": ["full", "dynamic"], "metrics": ["AP@0.1", ..., "CD"]},  optional
//    "rows": [{"name": "AV-Det 6-channel", "group": "self-supervised",
//              "published": "AV-Det 6-channel",               optional
//              "predictions": "pred.json"                     one file for every split,
//                         | {"full": "a.json", "dynamic": "b.json"},  or one per split
//              "heatmaps": "heatmaps/"                        or AV-Det heatmaps,
//              "baseline": "framediff", "preset": "fd.json",  or a baseline run here
//              "camera_motion": "auto",                       (preset, camera_motion optional: auto, on, off; true/false = on/off)
//              "seed": 1, "seeds": [{"seed": 2, "predictions": "p2.json" | "heatmaps": "h2/"}, ...]}],
//                                                             the same model trained with other seeds (optional)
//    "frames": {"dataset": "DIR" | "frames": "DIR" | "video": "FILE",
//               "fps": 30}}                 where baseline rows find their frames
// Groups: baseline, oracle, self-supervised, student. A row without
// predictions is listed as "not provided". Predictions win over heatmaps
// in one row; a baseline row has neither and needs "frames". The
// baseline's name and its preset are checked by the tables job
// (pipelines/tables.h).
// Seeds: a row with "seeds" names the seed of its own predictions ("seed")
// and lists the same model trained with other seeds, each with its
// predictions or heatmaps; the table reports such a row over all of them
// (report/paper_tables.h). The seeds are distinct integers in [0, 2^63),
// at most kMaxManifestSeeds runs in all; no baseline row has seeds.
// Metrics are "CD" or "AP@t" with t, all of the text after "@", a number in
// (0, 1]. Throws InputError naming the file and the JSON path.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace avdet {

inline constexpr size_t kMaxManifestSeeds = 1000;

// One more training of a row's model: its seed and where its output is.
struct ManifestSeedRun {
  uint64_t seed = 0;
  std::map<std::string, std::string> predictions;  // split -> file; "*": every split
  std::string heatmaps;                            // a directory, converted by the caller
};

struct ManifestRow {
  std::string name;
  std::string group = "self-supervised";
  std::string published;                           // row name in the published table
  std::map<std::string, std::string> predictions;  // split -> file; "*": every split
  std::string heatmaps;                            // a directory, converted by the caller
  std::string baseline;                            // a baseline's name, run by the caller
  std::string preset;                              // its preset file (io/baseline_preset.h); "" none
  std::string camera_motion;                       // its --camera-motion: auto, on, off; "" not given (auto)
  std::optional<uint64_t> seed;                    // the seed of predictions/heatmaps, where "seeds" is given
  std::vector<ManifestSeedRun> seeds;              // the other seeds' outputs
};

// Where a manifest's baseline rows find their frames: one of the three
// (baselines/frame_source.h reads them), and a directory's frame rate.
struct ManifestFrames {
  std::string dataset;  // the published layout
  std::string frames;   // a directory of images
  std::string video;    // a video file
  double fps = 0;       // frames per second of a directory, 0: unknown
};

struct Manifest {
  std::string path;
  std::string ground_truth;
  std::string splits_file;
  std::string table = "teacher";
  std::vector<std::string> splits;   // columns; default: every split of the splits file
  std::vector<std::string> metrics;  // default: AP@0.1, AP@0.2, AP@0.3, CD (teacher) / AP@0.1, AP@0.2, CD
  std::vector<ManifestRow> rows;
  ManifestFrames frames;
};

// Throws InputError naming the file and JSON path.
Manifest ReadManifest(const std::string& path);

// The IoU threshold of a metric "AP@t"; nullopt for any other text.
std::optional<double> ManifestApThreshold(const std::string& metric);

}  // namespace avdet
