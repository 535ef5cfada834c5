// Command lines of every avdet subcommand (cli/commands.h), parsed and run by
// the same CLI::App that main.cc builds. Tiny valid inputs are made once in
// a private directory: a one-scene synthetic dataset, a short recording
// with its images and labels, small frames with heatmaps, the samples'
// ground truth, predictions and manifest. The input's first byte picks a
// command and its template, a command line of valid arguments writing into
// the private directory; the rest, cut at NUL bytes, gives options: each
// part's first byte picks one of the command's numeric or enumerated
// options (its high bit: written as --name=value), the other bytes its
// value. A run may end with a CLI::ParseError, an InputError, an OutputError
// (an output path the fuzzer chose that cannot be written), or the
// std::invalid_argument the commands throw for a bad option value; any
// other exception aborts (every error must reach the user as one
// "avdet: error: <file>: <position>: <problem>" line).
//
// Values that would legitimately run long are refused before the run by
// extra validators (synth's length and scenes, resamples, threads, a tune
// grid's size, the SNRs of a sweep); `reproduce` writes into a folder it
// must refuse, so that only its option checks run.
#include <CLI/CLI.hpp>
#include <fcntl.h>
#include <sanitizer/common_interface_defs.h>
#include <unistd.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>
#include <typeinfo>
#include <vector>

#include "avdet/baselines/frame_source.h"
#include "avdet/cli/commands.h"
#include "avdet/cli/option_repeats.h"
#include "avdet/core/error.h"
#include "avdet/core/output_error.h"
#include "avdet/io/audio_file.h"
#include "avdet/io/image_sequence.h"
#include "avdet/synth/dataset_writer.h"
#include "fuzz_input.h"

namespace {

namespace fs = std::filesystem;

// One option the input may set: its name ("" for the command's first
// positional argument), its value in the template, the pattern the input's
// text fills ("{}"), whether it is a flag, and whether the template gives it
// (otherwise only an input that picks it does).
struct Option {
  std::string name;
  std::string value;
  bool on = true;
  std::string pattern = "{}";
  bool flag = false;
};

Option Off(std::string name, std::string value) { return Option{std::move(name), std::move(value), false}; }
Option Flag(std::string name) { return Option{std::move(name), "", false, "{}", true}; }

struct Template {
  std::vector<std::string> fixed;  // the command and its arguments that stay
  std::vector<Option> options;
};

std::string g_dir;
std::vector<Template> g_templates;
int g_stderr = -1;  // the fuzzer's own stderr, while the command's goes to /dev/null

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void Put(const std::string& path, const std::string& text) {
  fs::create_directories(fs::path(path).parent_path());
  std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
}

// A 4-channel, 4 s recording and its 32 images (named, never decoded) and
// labels, as one recording (--audio) and as a train layout (--dataset).
void WriteRecording(const std::string& wav, const std::string& images, const std::string& labels) {
  const int rate = 8000, channels = 4, frames = 4 * rate;
  std::vector<float> samples(static_cast<size_t>(frames) * channels);
  for (int i = 0; i < frames; ++i) {
    const double t = static_cast<double>(i) / rate;
    const double envelope = 0.05 + 0.9 * std::exp(-std::pow((t - 1.7) / 0.5, 2));
    for (int c = 0; c < channels; ++c) {
      samples[static_cast<size_t>(i) * channels + c] =
          static_cast<float>(envelope * (1.0 - 0.15 * c) * std::sin(2 * M_PI * (220 + 40 * c) * t));
    }
  }
  avdet::AudioFormat format;
  format.sample_rate = rate;
  format.channels = channels;
  fs::create_directories(fs::path(wav).parent_path());
  avdet::AudioWriter writer(wav, format, frames);
  writer.Write(samples.data(), frames);
  writer.Close();
  fs::create_directories(images);
  for (int n = 0; n < 32; ++n) {
    char name[64];
    std::snprintf(name, sizeof(name), "/img_%05d_%lld.jpg", n, 1632878897000LL + 100LL * n);
    Put(images + name, "");
  }
  Put(labels, "12 20\n");
}

// Refuses (as a validation error) a value of type T above `max`: the
// fuzzer's bound on what may run, not the command's.
template <class T>
void Cap(CLI::App& app, const char* command, const char* option, T max) {
  app.get_subcommand(command)->get_option(option)->check(CLI::Validator(
      [max](std::string& text) -> std::string {
        T v{};
        if (CLI::detail::lexical_cast(text, v) && !(v <= max)) return "above the fuzzer's bound";
        return "";
      },
      "FUZZ BOUND"));
}

// What main.cc builds, with the fuzzer's bounds.
void AddCommands(CLI::App& app) {
  app.require_subcommand(1);
  app.set_version_flag("--version", "avdet 0.1.0");
  avdet::cli::AddScoreCommand(app);
  avdet::cli::AddSynthCommand(app);
  avdet::cli::AddAudioCommands(app);
  avdet::cli::AddBaselineCommands(app);
  avdet::cli::AddTablesCommands(app);
  avdet::cli::AddDrawCommand(app);
  Cap<double>(app, "synth", "--minutes", 0.01);
  Cap<int64_t>(app, "synth", "--scenes", 1);
  Cap<int64_t>(app, "synth", "--threads", 2);
  Cap<int64_t>(app, "snr-sweep", "--seeds", 2);
  Cap<int64_t>(app, "tables", "--resamples", 20);
  for (const char* command : {"baseline", "tune"}) Cap<int64_t>(app, command, "--threads", 2);
  // A tune grid of at most 3 points.
  app.get_subcommand("tune")->get_option("--param")->check(CLI::Validator(
      [](std::string& text) -> std::string {
        const size_t eq = text.find('=');
        double from, to, step;
        char c1, c2;
        std::istringstream in(eq == std::string::npos ? "" : text.substr(eq + 1));
        if (!(in >> from >> c1 >> to >> c2 >> step)) return "";
        if (std::isfinite(from) && std::isfinite(to) && std::isfinite(step) && step > 0 && to >= from &&
            std::floor((to - from) / step + 1e-9) + 1 > 3) {
          return "above the fuzzer's bound";
        }
        return "";
      },
      "FUZZ BOUND"));
  avdet::cli::RefuseRepeats(app);
}

void MakeTemplates() {
  const std::string d = g_dir, samples = AVDET_SAMPLES_DIR;
  const std::string out = d + "/out";
  // The samples' ground truth, predictions, splits and manifest.
  for (const char* name : {"gt_coco.json", "pred.json", "splits.json", "manifest.json", "published-results.json",
                           "detections.json"}) {
    Put(d + "/" + name, Slurp(samples + "/" + name));
  }
  const std::string mc = std::string(AVDET_SOURCE_DIR) + "/tests/data/multiclass/mc_01_tiny";
  // A one-scene synthetic dataset, the smallest that has test images.
  avdet::synth::DatasetOptions synth;
  synth.out_dir = d + "/dataset";
  synth.scenes = 1;
  synth.dynamic_scenes = 0;
  synth.minutes = 0.01;
  synth.test_fraction = 1;
  synth.threads = 1;
  avdet::synth::WriteSyntheticDataset(synth);
  const std::string dataset_key = avdet::baselines::PlanDataset(synth.out_dir).pairs.at(0).key;
  // Small frames (from the dataset's), with a heatmap each.
  const std::vector<avdet::Frame> frames = avdet::ListFrames(synth.out_dir + "/train/street01/eval/cam0_rectified");
  fs::create_directories(d + "/frames");
  for (const avdet::Frame& f : frames) {
    cv::Mat small;
    cv::resize(cv::imread(f.path), small, cv::Size(120, 40), 0, 0, cv::INTER_AREA);
    cv::imwrite(d + "/frames/" + f.stem + ".png", small);
  }
  const std::string heatmap = Slurp(samples + "/heatmap_f32.npy");
  for (const avdet::Frame& f : frames) Put(d + "/heatmaps/" + f.stem + ".npy", heatmap);
  const std::string frames_key = avdet::baselines::PlanDirectory(d + "/frames").pairs.at(0).key;
  // A recording, alone and in a train layout.
  WriteRecording(d + "/recording/recording.wav", d + "/recording/cam0_rectified", d + "/recording/labels.txt");
  WriteRecording(d + "/train/rec.wav", d + "/train/rec/eval/cam0_rectified", d + "/train/rec/eval/labels.txt");
  // A preset for framediff, the template's baseline.
  Put(d + "/preset.json", "{\"avdet_preset\": 1, \"baseline\": \"framediff\", \"parameters\": {\"close\": 9}}\n");
  // A folder no command may replace (not written by avdet).
  Put(d + "/foreign/keep.txt", "not an avdet output\n");
  // A manifest over the dataset's test split, rows from predictions and a
  // baseline row run on the dataset with the preset.
  Put(d + "/dataset_manifest.json",
      "{\"ground_truth\": \"dataset/test\", \"splits\": \"splits.json\", \"table\": \"student\","
      " \"rows\": [{\"name\": \"Detections\", \"group\": \"baseline\", \"predictions\": \"dataset/test/vehicle_detections.json\"},"
      " {\"name\": \"Oracle\", \"group\": \"oracle\", \"predictions\": {\"full\": \"dataset/test/vehicle_detections.json\"}},"
      " {\"name\": \"Frame differencing\", \"group\": \"baseline\", \"baseline\": \"framediff\", \"preset\": \"preset.json\"},"
      " {\"name\": \"AV-Det 6-channel\", \"published\": \"AV-Det 6-channel\"}], \"frames\": {\"dataset\": \"dataset\"}}\n");

  const std::vector<Option> score = {
      {"--iou", "0.1,0.2"}, {"--protocol", "coco"}, {"--format", "json"}, Off("--classes", "vehicle"),
      Flag("--per-class"), Off("--pred-categories", "gt"), Flag("--coco-summary"),
      Off("--splits", d + "/splits.json"), {"--per-image", out + "/per_image.csv", true, out + "/per_image.{}"}, {"--max-dets", "100"},
      {"--cd-min-score", "0.5"}, Flag("--drop-unknown"), Flag("--no-curves"),
      Flag("--full-curves"), Flag("--timing")};
  const std::vector<Option> audio = {
      {"--labels-base", "0"}, {"--window", "0.1"}, {"--measure", "rms"}, {"--channels", "0,1"},
      {"--timestamp-unit", "auto"}, Off("--fps", "10"), {"--offset", "0"}, {"--positive", "0.15"},
      {"--negative", "0.15"}};
  std::vector<Option> sweep = audio;
  sweep.insert(sweep.end(), {{"--snr", "0,none"}, {"--seeds", "1"}, {"--seed", "1"},
                             {"--predictions", "0=" + d + "/pred.json", false, "{}=" + d + "/pred.json"},
                             Off("--gt", d + "/gt_coco.json")});
  const std::vector<Option> baseline = {
      {"", "framediff"}, {"--threads", "1"}, Off("--set", "threshold=25"), {"--flow-backend", "dis-ultrafast"},
      Flag("--camera-motion"), Off("--classes", "car,truck"), Off("--pred-categories", "coco"),
      Off("--input-size", "640"), Off("--heatmaps", d + "/heatmaps"), Flag("--quiet"), Off("--frame-gap", "0.1"),
      Off("--frame-gap-frames", "2"), Off("--preset", d + "/preset.json")};
  std::vector<Option> on_frames = baseline;
  on_frames.push_back(Off("--fps", "30"));
  on_frames.push_back({"--only", frames_key});
  std::vector<Option> on_dataset = baseline;
  on_dataset.insert(on_dataset.end(), {{"--only", dataset_key}, {"--detections", d + "/dataset/test/vehicle_detections.json"}});
  std::vector<Option> tune = on_dataset;
  tune.insert(tune.end(), {{"--param", "threshold=20:30:10"}, {"--tune-on", "full"}, {"--report-on", "full"},
                           {"--splits", d + "/splits.json"}, {"--preset-out", out + "/preset.json", true, out + "/preset.{}"}});
  const std::vector<Option> tables = {
      Flag("--compare-published"), Off("--published", d + "/published-results.json"),
      {"--resamples", "5"}, {"--seed", "1"}, Off("--compare", "Frame differencing,AV-Det"),
      {"--protocol", "coco"}, {"--cd-min-score", "0.5"}, Off("--curve-rows", "AV-Det"), {"--threads", "1"}};

  g_templates = {
      {{"score", "--gt", d + "/gt_coco.json", "--pred", d + "/pred.json", "--out", out + "/report"}, score},
      {{"score", "--gt", mc + "/gt_coco.json", "--pred", mc + "/pred.json", "--out", out + "/report"}, score},
      {{"synth", "--out", out + "/synth", "--quiet"},
       {{"--scenes", "1"}, {"--minutes", "0.004"}, {"--dynamic", "0"}, {"--seed", "1"}, {"--test-fraction", "0.5"},
        {"--encoding", "pcm16"}, {"--threads", "1"}}},
      {{"synth", "--out", d + "/foreign", "--quiet"},
       {{"--scenes", "1"}, {"--minutes", "0.01"}, {"--dynamic", "0"}, {"--seed", "1"}, {"--test-fraction", "0.5"},
        {"--encoding", "float"}, {"--threads", "1"}}},
      {{"heuristic", "--audio", d + "/recording/recording.wav", "--frames", d + "/recording/cam0_rectified",
        "--labels", d + "/recording/labels.txt", "--out", out + "/heuristic"},
       audio},
      {{"heuristic", "--dataset", d + "/train", "--out", out + "/heuristic"}, audio},
      {{"noise", d + "/recording/recording.wav", out + "/noisy.wav"},
       {{"--snr", "20"}, {"--seed", "1"}, Off("--per-window", "0.5")}},
      {{"noise", samples + "/audio.wav", out + "/noisy.wav"}, {{"--snr", "20"}, {"--seed", "1"}, Off("--per-window", "0.01")}},
      {{"snr-sweep", "--dataset", d + "/train", "--out", out + "/sweep"}, sweep},
      {{"baseline", "--frames", d + "/frames", "--out", out + "/baseline.json"}, on_frames},
      {{"baseline", "--dataset", d + "/dataset", "--out", out + "/baseline.json"}, on_dataset},
      {{"tune", "--dataset", d + "/dataset"}, tune},
      {{"tables", "--manifest", d + "/manifest.json", "--out", out + "/tables"}, tables},
      {{"tables", "--manifest", d + "/dataset_manifest.json", "--out", out + "/tables"}, tables},
      {{"reproduce", "--out", d + "/foreign"},
       {{"--seed", "1"}, Off("--row", "AV-Det 1-channel=" + d + "/pred.json"), {"--threads", "1"}, {"--resamples", "10"}}},
  };
}

// Messages of the standard library's number conversions: a std::stod or
// std::stoi left unchecked, not a message for the user.
bool IsBareConversion(const char* what) {
  for (const char* name : {"stoi", "stol", "stoll", "stoul", "stoull", "stof", "stod", "stold"}) {
    if (std::strcmp(what, name) == 0) return true;
  }
  return false;
}

class QuietOutput {
 public:
  QuietOutput() {
    std::fflush(stdout);
    std::fflush(stderr);
    out_ = ::dup(1);
    err_ = ::dup(2);
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, 1);
    ::dup2(null, 2);
    ::close(null);
  }
  ~QuietOutput() { Restore(); }
  void Restore() {
    if (out_ < 0) return;
    std::fflush(stdout);
    std::fflush(stderr);
    ::dup2(out_, 1);
    ::dup2(err_, 2);
    ::close(out_);
    ::close(err_);
    out_ = err_ = -1;
  }

 private:
  int out_ = -1, err_ = -1;
};

[[noreturn]] void Finding(QuietOutput& quiet, const std::vector<std::string>& argv, const char* type, const char* what) {
  quiet.Restore();
  std::fprintf(stderr, "cli_options: an exception the CLI does not report as an error line:\n  %s: %s\n  avdet",
               type, what);
  for (size_t i = 1; i < argv.size(); ++i) std::fprintf(stderr, " '%s'", avdet::PrintableText(argv[i]).c_str());
  std::fprintf(stderr, "\n");
  std::abort();
}

}  // namespace

// What system libraries keep until exit, as tests/lsan.supp: fontconfig's
// caches (PLplot's cairo driver), libusb's device lists (OpenCV's videoio).
extern "C" const char* __lsan_default_suppressions() { return "leak:libfontconfig.so\nleak:libusb-1.0.so\n"; }

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  g_dir = avdet::fuzz::PrivateDirectory();
  MakeTemplates();
  // Sanitizer reports go to the fuzzer's stderr even while a command's is quiet.
  g_stderr = ::dup(2);
  __sanitizer_set_report_fd(reinterpret_cast<void*>(static_cast<intptr_t>(g_stderr)));
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const Template& t = g_templates[data[0] % g_templates.size()];
  std::vector<Option> options = t.options;
  std::vector<bool> with_equals(options.size(), false);
  // The parts: <option byte><value>, cut at NUL bytes.
  const std::string_view rest(reinterpret_cast<const char*>(data) + 1, size - 1);
  for (size_t at = 0; at < rest.size();) {
    size_t end = rest.find('\0', at);
    if (end == std::string_view::npos) end = rest.size();
    const std::string_view part = rest.substr(at, end - at);
    at = end + 1;
    if (part.empty()) continue;
    const auto byte = static_cast<unsigned char>(part[0]);
    Option& o = options[(byte & 0x7f) % options.size()];
    o.value = o.pattern;
    o.value.replace(o.value.find("{}"), 2, part.substr(1));
    o.on = true;
    with_equals[&o - options.data()] = (byte & 0x80) != 0;
  }
  std::vector<std::string> argv = {"avdet", t.fixed[0]};
  for (const Option& o : options) {
    if (o.name.empty()) argv.push_back(o.value);
  }
  argv.insert(argv.end(), t.fixed.begin() + 1, t.fixed.end());
  for (size_t k = 0; k < options.size(); ++k) {
    const Option& o = options[k];
    if (o.name.empty() || !o.on) continue;
    std::string value = o.value;
    // A sweep of at most 3 SNRs.
    if (t.fixed[0] == "snr-sweep" && o.name == "--snr") {
      int commas = 0;
      for (size_t i = 0; i < value.size(); ++i) {
        if (value[i] == ',' && ++commas == 3) {
          value.resize(i);
          break;
        }
      }
    }
    if (with_equals[k]) {
      argv.push_back(o.name + "=" + value);
    } else if (o.flag) {
      argv.push_back(o.name);
    } else {
      argv.push_back(o.name);
      argv.push_back(value);
    }
  }
  std::vector<const char*> c_argv;
  for (const std::string& a : argv) c_argv.push_back(a.c_str());

  fs::create_directories(g_dir + "/out");
  CLI::App app{"avdet: evaluate and benchmark moving-vehicle detectors"};
  AddCommands(app);
  QuietOutput quiet;
  try {
    app.parse(static_cast<int>(c_argv.size()), c_argv.data());
  } catch (const CLI::ParseError&) {
  } catch (const avdet::InputError&) {
  } catch (const avdet::OutputError&) {
  } catch (const std::invalid_argument& e) {
    if (IsBareConversion(e.what())) Finding(quiet, argv, typeid(e).name(), e.what());
  } catch (const std::exception& e) {
    Finding(quiet, argv, typeid(e).name(), e.what());
  }
  quiet.Restore();
  std::error_code ec;
  fs::remove_all(g_dir + "/out", ec);
  return 0;
}
