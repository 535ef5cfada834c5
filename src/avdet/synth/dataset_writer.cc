#include "avdet/synth/dataset_writer.h"

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <mutex>
#include <random>
#include <stdexcept>
#include <thread>

#include "avdet/core/parallel.h"
#include "avdet/core/output_error.h"
#include "avdet/core/random.h"
#include "avdet/io/atomic_file.h"
#include "avdet/io/coco_writer.h"
#include "avdet/io/json_text.h"
#include "avdet/io/output_files.h"
#include "avdet/io/voc_writer.h"
#include "avdet/synth/audio_synth.h"
#include "avdet/synth/render.h"
#include "avdet/synth/scene.h"

namespace avdet::synth {
namespace fs = std::filesystem;
namespace {

using Json = nlohmann::ordered_json;

void WriteJpeg(const std::string& path, const cv::Mat& img, int quality) {
  std::vector<uchar> bytes;
  if (!cv::imencode(".jpg", img, bytes, {cv::IMWRITE_JPEG_QUALITY, quality})) {
    throw OutputError(path, "JPEG encoding failed");
  }
  WriteFileAtomically(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

// labels.txt: one line "start end" per run of frames holding a moving
// vehicle; 0-based frame indices, both ends inclusive.
std::string LabelsText(const std::vector<bool>& has_vehicle) {
  std::string out;
  const int n = static_cast<int>(has_vehicle.size());
  for (int i = 0; i < n;) {
    if (!has_vehicle[static_cast<size_t>(i)]) {
      ++i;
      continue;
    }
    int j = i;
    while (j + 1 < n && has_vehicle[static_cast<size_t>(j + 1)]) ++j;
    out += std::to_string(i) + " " + std::to_string(j) + "\n";
    i = j + 1;
  }
  return out;
}

struct SceneOutput {
  SceneSummary summary;
  Json coco_images = Json::array();
  Json coco_annotations = Json::array();  // image ids local to the scene, fixed up later
  Json static_annotations = Json::array(); // the parked vehicles' boxes, the same image ids
  std::vector<CocoResult> detections;     // every visible vehicle, moving or parked
};

SceneOutput WriteScene(const DatasetOptions& options, const Scene& scene,
                       const std::function<void(const std::string&)>& progress) {
  SceneOutput out;
  const std::string name = scene.options.name;
  const fs::path train = fs::path(options.out_dir) / "train";
  const fs::path frames_dir = train / name / "eval" / "cam0_rectified";
  const fs::path test_dir = fs::path(options.out_dir) / "test" / name;
  fs::create_directories(frames_dir);
  fs::create_directories(test_dir);
  WriteFileAtomically((train / name / "scene.json").string(), SceneJson(scene));

  // Audio, block by block.
  {
    AudioFormat format{scene.options.sample_rate, Scene::kMicrophones, options.encoding};
    AudioWriter writer((train / (name + ".wav")).string(), format, scene.NumSamples());
    AudioSynthesizer synth(scene);
    const int64_t block = scene.options.sample_rate;
    std::vector<float> buffer(static_cast<size_t>(block) * Scene::kMicrophones);
    for (int64_t first = 0; first < scene.NumSamples(); first += block) {
      const int64_t n = std::min(block, scene.NumSamples() - first);
      synth.Render(first, n, buffer.data());
      writer.Write(buffer.data(), n);
    }
    writer.Close();
    out.summary.clipped_samples = writer.clipped_samples();
  }
  if (progress) progress(name + ": audio written");

  // Frames, the test split and labels.
  std::mt19937_64 pick(scene.options.seed ^ 0x5DEECE66DULL);
  std::mt19937_64 scores(scene.options.seed ^ 0x2545F4914F6CDD1DULL);
  const FrameRenderer renderer(scene);
  std::vector<bool> has_vehicle(static_cast<size_t>(scene.NumFrames()));
  for (int n = 0; n < scene.NumFrames(); ++n) {
    const cv::Mat img = renderer.Render(n);
    const std::string stem = scene.FrameName(n);
    WriteJpeg((frames_dir / (stem + ".jpg")).string(), img, options.jpeg_quality);
    const std::vector<FrameObject> objects = MovingVehiclesInFrame(scene, n);
    has_vehicle[static_cast<size_t>(n)] = !objects.empty();
    out.summary.frames_with_vehicle += objects.empty() ? 0 : 1;
    const bool test = static_cast<double>(pick() >> 11) * 0x1.0p-53 < options.test_fraction;
    if (!test) continue;
    WriteJpeg((test_dir / (stem + ".jpg")).string(), img, options.jpeg_quality);
    VocAnnotation voc;
    voc.folder = name;
    voc.filename = stem + ".jpg";
    voc.path = name + "/" + stem + ".jpg";  // relative: the same bytes wherever written
    voc.width = scene.camera.width;
    voc.height = scene.camera.height;
    const int64_t image_id = static_cast<int64_t>(out.coco_images.size());
    out.coco_images.push_back({{"id", image_id}, {"file_name", name + "/" + stem + ".jpg"},
                               {"width", scene.camera.width}, {"height", scene.camera.height}});
    for (const FrameObject& o : objects) {
      VocObject object;
      object.box = o.box;
      object.truncated = o.truncated;
      voc.objects.push_back(object);
      // COCO holds the same integer corners the XML holds.
      const double x0 = std::round(o.box.x), y0 = std::round(o.box.y);
      const double x1 = std::round(o.box.Right()), y1 = std::round(o.box.Bottom());
      out.coco_annotations.push_back({{"image_id", image_id}, {"category_id", 1},
                                      {"bbox", {x0, y0, x1 - x0, y1 - y0}},
                                      {"area", (x1 - x0) * (y1 - y0)}, {"iscrowd", 0},
                                      {"vehicle_id", o.vehicle_id}});
      ++out.summary.test_boxes;
    }
    // The parked vehicles in view: projected and kept by the rule the moving
    // ones are (ParkedVehiclesInFrame: the same share in view and least
    // size; a vehicle in front hides none of either), the same integer corners.
    const std::vector<Box> parked = ParkedVehiclesInFrame(scene, n);
    for (const Box& b : parked) {
      const double x0 = std::round(b.x), y0 = std::round(b.y);
      const double x1 = std::round(b.Right()), y1 = std::round(b.Bottom());
      out.static_annotations.push_back({{"image_id", image_id}, {"category_id", 1},
                                        {"bbox", {x0, y0, x1 - x0, y1 - y0}},
                                        {"area", (x1 - x0) * (y1 - y0)}, {"iscrowd", 0}});
    }
    WriteVocFile((test_dir / (stem + ".xml")).string(), voc);
    // What an ideal pre-trained detector reports: every vehicle in view,
    // moving or parked, with scores that do not tell them apart.
    std::vector<Box> seen;
    for (const FrameObject& o : objects) seen.push_back(o.box);
    for (const Box& b : parked) seen.push_back(b);
    for (const Box& b : seen) {
      const double score = 0.6 + 0.35 * static_cast<double>(scores() >> 11) * 0x1.0p-53;
      out.detections.push_back({name + "/" + stem, 3, b, score});  // 3: COCO's "car"
    }
    ++out.summary.test_images;
  }
  WriteFileAtomically((train / name / "eval" / "labels.txt").string(), LabelsText(has_vehicle));
  if (progress) progress(name + ": " + std::to_string(scene.NumFrames()) + " frames written");

  out.summary.name = name;
  out.summary.dynamic = scene.options.dynamic;
  out.summary.frames = scene.NumFrames();
  out.summary.vehicles = static_cast<int>(scene.vehicles.size());
  return out;
}

}  // namespace

bool DatasetOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (out_dir.empty()) return fail("an output directory is required");
  if (scenes < 1 || scenes > kMaxScenes) return fail("--scenes must lie in [1, " + std::to_string(kMaxScenes) + "]");
  if (dynamic_scenes < 0 || dynamic_scenes > scenes) return fail("--dynamic must lie in [0, --scenes]");
  if (!(shake >= 0 && shake <= kMaxShake)) return fail("--shake must lie in [0, 10]");
  if (!(vehicles_per_minute >= 0 && vehicles_per_minute <= 600)) return fail("--vehicles-per-minute must lie in [0, 600]");
  if (parked_vehicles < -1 || parked_vehicles > kMaxParkedVehicles) {
    return fail("--parked-vehicles must lie in [0, " + std::to_string(kMaxParkedVehicles) + "] (-1: 1 to 3 drawn per scene)");
  }
  if (!(minutes >= kMinSceneMinutes && minutes <= kMaxSceneMinutes)) {
    return fail("--minutes must lie in [0.01, 600] (a scene of 0.6 s to 10 hours)");
  }
  if (!(test_fraction > 0) || test_fraction > 1) return fail("the test fraction must lie in (0, 1]");
  if (jpeg_quality < 1 || jpeg_quality > 100) return fail("JPEG quality must lie in [1, 100]");
  if (threads < 0) return fail("threads must be >= 0");
  return true;
}

SceneOptions SceneOptionsFor(const DatasetOptions& options, int k) {
  SceneOptions s;
  // The last `dynamic_scenes` scenes are handheld.
  s.dynamic = k >= options.scenes - options.dynamic_scenes;
  char name[64];
  std::snprintf(name, sizeof(name), "street%02d%s", k + 1, s.dynamic ? "_handheld" : "");
  s.name = name;
  s.duration_s = options.minutes * 60.0;
  s.seed = DeriveSeed(options.seed, static_cast<uint64_t>(k));
  s.test_fraction = options.test_fraction;
  s.vehicle_rate = options.vehicles_per_minute / 60.0;
  s.parked_vehicles = options.parked_vehicles;
  s.shake = options.shake;
  return s;
}

namespace {

// Writes the dataset into options.out_dir, which exists and is empty.
std::vector<SceneSummary> WriteDatasetInto(const DatasetOptions& options,
                                           const std::function<void(const std::string&)>& progress) {
  std::vector<Scene> scenes;
  for (int k = 0; k < options.scenes; ++k) scenes.push_back(GenerateScene(SceneOptionsFor(options, k)));

  std::vector<SceneOutput> outputs(scenes.size());
  std::mutex progress_mutex;
  auto report = [&](const std::string& line) {
    if (!progress) return;
    std::lock_guard<std::mutex> lock(progress_mutex);
    progress(line);
  };
  const size_t threads = std::min<size_t>(
      scenes.size(), options.threads > 0 ? static_cast<size_t>(options.threads)
                                         : std::max(1u, std::thread::hardware_concurrency()));
  // Every scene is written; the first scene's failure is rethrown.
  ParallelFor(scenes.size(), static_cast<int>(std::max<size_t>(threads, 1)),
              [&](size_t k) { outputs[k] = WriteScene(options, scenes[k], report); });

  // The ideal detector's COCO results, scene by scene.
  std::vector<CocoResult> all_detections;
  for (const SceneOutput& o : outputs) {
    all_detections.insert(all_detections.end(), o.detections.begin(), o.detections.end());
  }
  WriteCocoResultsFile((fs::path(options.out_dir) / "test" / "vehicle_detections.json").string(), all_detections);
  // COCO ground truth of the test split: ids numbered across scenes; the
  // static vehicles' file holds the same images and ids.
  Json images = Json::array(), annotations = Json::array(), static_annotations = Json::array();
  int64_t base = 1, annotation_id = 1, static_id = 1;
  auto renumber = [&](Json& a, int64_t* id) {
    a["image_id"] = a["image_id"].get<int64_t>() + base;
    Json ordered = {{"id", (*id)++}};
    for (auto& [key, value] : a.items()) ordered[key] = value;
    return ordered;
  };
  for (SceneOutput& o : outputs) {
    for (Json& image : o.coco_images) {
      image["id"] = image["id"].get<int64_t>() + base;
      images.push_back(image);
    }
    for (Json& a : o.coco_annotations) annotations.push_back(renumber(a, &annotation_id));
    for (Json& a : o.static_annotations) static_annotations.push_back(renumber(a, &static_id));
    base += static_cast<int64_t>(o.coco_images.size());
  }
  const Json categories = Json::array({{{"id", 1}, {"name", "vehicle"}, {"supercategory", "vehicle"}}});
  Json coco = {{"info", {{"description", "avdet synthetic audio-visual vehicles, test split"},
                         {"seed", options.seed}}},
               {"images", images},
               {"annotations", annotations},
               {"categories", categories}};
  WriteFileAtomically((fs::path(options.out_dir) / "test" / "coco_gt.json").string(), JsonText(coco) + "\n");
  Json statics = {{"info", {{"description", "avdet synthetic audio-visual vehicles, test split: parked (static) vehicles"},
                            {"seed", options.seed}}},
                  {"images", images},
                  {"annotations", static_annotations},
                  {"categories", categories}};
  WriteFileAtomically((fs::path(options.out_dir) / "test" / "static_vehicles.json").string(), JsonText(statics) + "\n");

  Json summary = Json::array();
  std::vector<SceneSummary> result;
  for (const SceneOutput& o : outputs) {
    const SceneSummary& s = o.summary;
    summary.push_back({{"name", s.name}, {"dynamic", s.dynamic}, {"frames", s.frames},
                       {"frames_with_moving_vehicle", s.frames_with_vehicle},
                       {"vehicles", s.vehicles}, {"test_images", s.test_images},
                       {"test_boxes", s.test_boxes}, {"clipped_samples", s.clipped_samples}});
    result.push_back(s);
  }
  Json dataset = {
      {"generator", "avdet synth"},
      {"options", {{"scenes", options.scenes}, {"dynamic", options.dynamic_scenes},
                   {"minutes", options.minutes}, {"vehicles_per_minute", options.vehicles_per_minute},
                   {"parked_vehicles", options.parked_vehicles}, {"seed", options.seed},
                   {"test_fraction", options.test_fraction}, {"jpeg_quality", options.jpeg_quality},
                   {"encoding", options.encoding == SampleEncoding::kPcm16 ? "pcm16" : "float32"}}},
      {"layout", {{"audio", "train/<scene>.wav: 7 channels (0-5 the circle, 6 the centre), 44100 Hz"},
                  {"frames", "train/<scene>/eval/cam0_rectified/img_<number>_<timestamp>.jpg, 5 Hz"},
                  {"labels", "train/<scene>/eval/labels.txt: 'start end' per run, 0-based, inclusive"},
                  {"timestamp", "milliseconds; frame n at origin + 200 n"},
                  {"test", "test/<scene>/img_<number>_<timestamp>.{jpg,xml} (Pascal VOC); test/coco_gt.json"},
                  {"static", "test/static_vehicles.json: the parked vehicles' boxes of the test images, COCO ground truth with coco_gt.json's images (avdet score --static)"},
                  {"detections", "test/vehicle_detections.json: an ideal detector's output, every vehicle in view (moving or parked), COCO results"},
                  {"truth", "train/<scene>/scene.json"}}},
      {"scenes", summary}};
  // Only where it is not the default, so that a default dataset keeps its bytes.
  if (options.shake != 1.0) dataset["options"]["shake"] = options.shake;
  WriteFileAtomically((fs::path(options.out_dir) / "dataset.json").string(), JsonText(dataset, 1) + "\n");

  // Contact sheet: six frames with vehicles, from the first scene and the first handheld one.
  std::vector<int> picks;
  const Scene& first = scenes.front();
  const Scene& handheld = scenes.back();
  auto with_vehicles = [](const Scene& s, int want) {
    std::vector<int> frames;
    for (int n = 0; n < s.NumFrames() && static_cast<int>(frames.size()) < want; n += 7) {
      if (!MovingVehiclesInFrame(s, n).empty()) frames.push_back(n);
    }
    return frames;
  };
  const FrameRenderer r0(first), r1(handheld);
  cv::Mat top = ContactSheet(first, r0, with_vehicles(first, 4));
  cv::Mat bottom = ContactSheet(handheld, r1, with_vehicles(handheld, 2));
  cv::Mat sheet;
  cv::vconcat(std::vector<cv::Mat>{top, bottom}, sheet);
  std::vector<uchar> png;
  cv::imencode(".png", sheet, png);
  WriteFileAtomically((fs::path(options.out_dir) / "contact_sheet.png").string(),
                      std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
  if (progress) progress("contact sheet written");
  return result;
}

}  // namespace

std::vector<SceneSummary> WriteSyntheticDataset(const DatasetOptions& options,
                                                const std::function<void(const std::string&)>& progress,
                                                const std::function<void(const std::string&)>& complete) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  // Written whole into a temporary folder, then moved into place: an
  // interrupted or failed run leaves no partial dataset, and an existing
  // folder is replaced only if avdet wrote it.
  OutputFolder folder(options.out_dir, "synth");
  DatasetOptions into = options;
  into.out_dir = folder.work();
  std::vector<SceneSummary> result = WriteDatasetInto(into, progress);
  if (complete) complete(folder.work());
  folder.Commit();
  return result;
}

}  // namespace avdet::synth
