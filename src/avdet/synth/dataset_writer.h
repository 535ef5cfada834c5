// `avdet synth`: a synthetic dataset in the published Freiburg Audio-Visual
// Vehicles layout (docs/synthetic-dataset.md):
//
//   OUT/train/<scene>.wav                       7-channel audio, 44.1 kHz
//   OUT/train/<scene>/eval/cam0_rectified/      every frame, img_<n>_<t>.jpg
//   OUT/train/<scene>/eval/labels.txt           runs of frames with a moving vehicle
//   OUT/train/<scene>/scene.json                what the generator knew
//   OUT/test/<scene>/img_<n>_<t>.{jpg,xml}      the annotated test split (VOC)
//   OUT/test/coco_gt.json                       the same boxes as COCO
//   OUT/test/static_vehicles.json               the parked vehicles' boxes, COCO, the same images
//   OUT/dataset.json                            options, scenes, layout notes
//   OUT/contact_sheet.png                       a few frames with boxes drawn
//
// Same options and seed, same bytes.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "avdet/io/audio_file.h"
#include "avdet/synth/scene.h"

namespace avdet::synth {

// The bounds of DatasetOptions: a scene of at least 0.6 s (three frames at
// 5 Hz), at most 10 hours, and at most 1000 scenes.
inline constexpr double kMinSceneMinutes = 0.01;
inline constexpr double kMaxSceneMinutes = 600;
inline constexpr int kMaxScenes = 1000;

struct DatasetOptions {
  std::string out_dir;
  // The paper's dataset: nine scenes, two of them handheld (Sec. IV).
  int scenes = 9;              // scenes in all, 1..kMaxScenes
  int dynamic_scenes = 2;      // of which handheld (named *_handheld)
  double shake = 1.0;          // the handheld scenes' motion (SceneOptions::shake), [0, 10]
  double minutes = 1.0;        // per scene, kMinSceneMinutes..kMaxSceneMinutes
  // Mean vehicle arrivals per minute, both lanes together, before the quiet
  // stretches (SceneOptions::vehicle_rate), [0, 600].
  double vehicles_per_minute = 3.75;
  // Parked vehicles per scene (SceneOptions::parked_vehicles): -1 drawn
  // (1 to 3), else 0..kMaxParkedVehicles.
  int parked_vehicles = -1;
  uint64_t seed = 1;
  double test_fraction = 0.12; // share of frames in the annotated test split
  int jpeg_quality = 92;
  SampleEncoding encoding = SampleEncoding::kPcm16;
  int threads = 0;             // 0: one per hardware thread

  bool IsValid(std::string* error) const;
};

struct SceneSummary {
  std::string name;
  bool dynamic = false;
  int frames = 0;
  int test_images = 0;
  int test_boxes = 0;
  int vehicles = 0;
  int frames_with_vehicle = 0;
  int64_t clipped_samples = 0;
};

// Writes the dataset; `progress` (may be empty) receives one line per step;
// `complete` (may be empty) runs on the whole dataset in its temporary
// folder (its root, as an argument) before that is put in place, to add
// files that belong to it (pipelines/spectrograms.h: the snippets).
std::vector<SceneSummary> WriteSyntheticDataset(const DatasetOptions& options,
                                                const std::function<void(const std::string&)>& progress = {},
                                                const std::function<void(const std::string&)>& complete = {});

// Scene k's options under `options` (its name, seed, duration, dynamics).
SceneOptions SceneOptionsFor(const DatasetOptions& options, int k);

}  // namespace avdet::synth
