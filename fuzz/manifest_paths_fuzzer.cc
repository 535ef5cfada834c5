// An `avdet tables` manifest together with the files it names
// (report/paper_tables.h): the input is up to four parts separated by a line
// "@@", written to manifest.json, pred.json, pred_b.json and the first
// image's heatmap, heatmaps/<key>.npy, beside a fixed ground truth
// (gt_coco.json), a splits file (splits.json), the other images' heatmaps
// and a directory (a_directory/). The manifest then goes where `avdet
// tables` takes it: its paths resolved, heatmap rows turned into boxes, each
// row's predictions read and scored, the tables rendered.
#include <cctype>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "avdet/baselines/baseline.h"
#include "avdet/baselines/heatmap.h"
#include "avdet/io/atomic_file.h"
#include "avdet/io/ground_truth_reader.h"
#include "avdet/io/output_files.h"
#include "avdet/report/paper_tables.h"
#include "fuzz_input.h"

namespace {

namespace fs = std::filesystem;

constexpr std::string_view kSeparator = "\n@@\n";

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void Put(const std::string& path, const std::string& text) {
  fs::create_directories(fs::path(path).parent_path());
  std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
}

std::string g_dir;
std::string g_first_heatmap;  // heatmaps/<first key>.npy

// What `avdet tables` does with a manifest (cli/tables_command.cc), without
// the PR curves' plots.
void RunTables(const std::string& manifest_path) {
  avdet::Manifest manifest = avdet::ReadManifest(manifest_path);
  const std::string out = g_dir + "/out";
  std::vector<std::string> inputs = {manifest.path, manifest.ground_truth, manifest.splits_file};
  for (const avdet::ManifestRow& row : manifest.rows) {
    for (const auto& [split, file] : row.predictions) inputs.push_back(file);
    inputs.push_back(row.heatmaps);
  }
  avdet::RefuseOutputOverInput(out, inputs);
  avdet::OutputFolder folder(out, "tables");
  // Heatmap rows become predictions files, at the ground truth's image sizes.
  const avdet::GroundTruthSet gt = avdet::ReadGroundTruth(manifest.ground_truth);
  for (avdet::ManifestRow& row : manifest.rows) {
    if (row.heatmaps.empty() || !row.predictions.empty()) continue;
    avdet::baselines::BaselineRun run;
    avdet::baselines::HeatmapOptions options;
    options.dir = row.heatmaps;
    for (const avdet::ImageInfo& image : gt.images()) {
      if (image.width <= 0 || image.height <= 0) {
        throw avdet::InputError(manifest.ground_truth, image.key, "the image size is needed to scale its heatmap");
      }
      run.keys.push_back(image.key);
      run.boxes.push_back(avdet::baselines::HeatmapBoxes(
          avdet::baselines::ReadHeatmap(avdet::baselines::FindHeatmap(row.heatmaps, image.key)),
          cv::Size(image.width, image.height), options));
    }
    std::string name = row.name;
    for (char& c : name) {
      if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
    }
    const std::string path = (fs::path(folder.work()) / (name + ".heatmap_boxes.json")).string();
    avdet::WriteFileAtomically(path, avdet::baselines::ResultsJson(run));
    row.predictions["*"] = path;
  }
  avdet::TableOptions options;
  options.bootstrap.resamples = 5;
  options.compare_published = true;
  const avdet::PaperTable table = avdet::BuildPaperTable(manifest, options);
  avdet::RenderPaperTableMarkdown(table);
  avdet::RenderPaperTableLatex(table);
  avdet::RenderPaperTableCsv(table);
  avdet::PaperTableJson(table).dump(1);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  g_dir = avdet::fuzz::PrivateDirectory();
  const std::string samples = AVDET_SAMPLES_DIR;
  Put(g_dir + "/gt_coco.json", Slurp(samples + "/gt_coco.json"));
  Put(g_dir + "/splits.json", Slurp(samples + "/splits.json"));
  fs::create_directories(g_dir + "/a_directory");
  const std::string heatmap = Slurp(samples + "/heatmap_f32.npy");
  const avdet::GroundTruthSet gt = avdet::ReadGroundTruth(g_dir + "/gt_coco.json");
  for (const avdet::ImageInfo& image : gt.images()) {
    const std::string path = g_dir + "/heatmaps/" + image.key + ".npy";
    if (g_first_heatmap.empty()) g_first_heatmap = path;
    Put(path, heatmap);
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const char* kNames[] = {"manifest.json", "pred.json", "pred_b.json", nullptr};
  std::string_view input(reinterpret_cast<const char*>(data), size);
  std::string manifest;
  for (int part = 0; part < 4; ++part) {
    size_t end = part < 3 ? input.find(kSeparator) : std::string_view::npos;
    const std::string_view text = input.substr(0, end);
    const std::string path = kNames[part] ? g_dir + "/" + kNames[part] : g_first_heatmap;
    Put(path, std::string(text));
    if (part == 0) manifest = path;
    input = end == std::string_view::npos ? std::string_view() : input.substr(end + kSeparator.size());
  }
  avdet::fuzz::Accept([&] { RunTables(manifest); });
  std::error_code ec;
  fs::remove_all(g_dir + "/out", ec);
  return 0;
}
