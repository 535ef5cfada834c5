// avdet synth: write a synthetic audio-visual vehicles dataset.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>

#include "avdet/cli/commands.h"
#include "avdet/io/output_files.h"
#include "avdet/pipelines/spectrograms.h"
#include "avdet/synth/dataset_writer.h"

namespace avdet::cli {
namespace {

struct SynthArgs {
  synth::DatasetOptions options;
  std::string encoding = "pcm16";
  bool quiet = false;
  bool spectrograms = false;    // the published per-image snippets too
  SpectrogramJobOptions snippets;
};

void RunSynth(const SynthArgs& args) {
  synth::DatasetOptions options = args.options;
  options.encoding = args.encoding == "float" ? SampleEncoding::kFloat32 : SampleEncoding::kPcm16;
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  const auto start = std::chrono::steady_clock::now();
  auto progress = [&](const std::string& line) {
    if (args.quiet) return;
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::fprintf(stderr, "avdet synth [%6.1f s] %s\n", s, line.c_str());
  };
  const auto scenes = args.spectrograms ? WriteSyntheticDatasetWithSnippets(options, args.snippets, progress)
                                        : synth::WriteSyntheticDataset(options, progress);
  std::printf("wrote %s: %zu scenes\n", options.out_dir.c_str(), scenes.size());
  for (const auto& s : scenes) {
    std::printf("  %-18s %s  %4d frames (%d with a moving vehicle), %d vehicles, %d test images, %d boxes%s\n",
                s.name.c_str(), s.dynamic ? "handheld" : "static  ", s.frames, s.frames_with_vehicle,
                s.vehicles, s.test_images, s.test_boxes,
                s.clipped_samples ? (", " + std::to_string(s.clipped_samples) + " clipped samples").c_str() : "");
  }
}

}  // namespace

void AddSynthCommand(CLI::App& app) {
  auto args = std::make_shared<SynthArgs>();
  CLI::App* cmd = app.add_subcommand(
      "synth", "write a synthetic dataset in the Freiburg Audio-Visual Vehicles layout");
  cmd->add_option("--out", args->options.out_dir, "output directory")->required();
  cmd->add_option("--scenes", args->options.scenes, "number of scenes")->capture_default_str();
  cmd->add_option("--minutes", args->options.minutes, "length of each scene in minutes")
      ->capture_default_str();
  cmd->add_option("--vehicles-per-minute", args->options.vehicles_per_minute,
                  "mean vehicle arrivals per minute in each scene, both lanes (before its quiet stretches)")
      ->capture_default_str();
  cmd->add_option("--parked-vehicles", args->options.parked_vehicles,
                  "parked vehicles on the far sidewalk of each scene (-1: 1 to 3, drawn)")
      ->capture_default_str();
  cmd->add_option("--dynamic", args->options.dynamic_scenes,
                  "how many of the scenes are handheld (camera and array shake)")
      ->capture_default_str();
  cmd->add_option("--shake", args->options.shake,
                  "the handheld scenes' motion, a multiple of the mild default (3: a shaking mast, up to tens of "
                  "pixels a frame), [0, 10]")
      ->capture_default_str();
  cmd->add_option("--seed", args->options.seed, "random seed; same seed, same bytes")
      ->check(Seed())
      ->capture_default_str();
  cmd->add_option("--test-fraction", args->options.test_fraction,
                  "share of frames in the annotated test split")
      ->capture_default_str();
  cmd->add_option("--encoding", args->encoding, "audio samples: pcm16 or float")
      ->check(CLI::IsMember({"pcm16", "float"}))
      ->capture_default_str();
  cmd->add_option("--threads", args->options.threads, "threads (0: one per core)")
      ->capture_default_str();
  cmd->add_flag("--quiet", args->quiet, "no progress lines");
  cmd->add_flag("--spectrograms", args->spectrograms,
                "also the published per-image snippets (as `avdet spectrograms` writes them into train/)");
  cmd->add_flag("!--no-snippet-wav", args->snippets.wav, "with --spectrograms: the spectrogram PNGs only");
  cmd->callback([args] { RunSynth(*args); });
}

}  // namespace avdet::cli

// Temporaries of this module's commands go to the program's registry, which
// its interrupt handler empties (output_files.h).
extern "C" __attribute__((visibility("default"))) void avdet_use_temporary_registry(
    const avdet::TemporaryRegistryHooks* hooks) {
  avdet::UseTemporaryRegistry(*hooks);
}

// The models module's stage for `reproduce`, where it is built.
extern "C" __attribute__((visibility("default"))) void avdet_use_model_stage(void* stage) {
  avdet::cli::UseModelStage(reinterpret_cast<avdet::cli::ModelStageFn>(stage));
}

// The entry point avdet's main looks up in this module.
extern "C" __attribute__((visibility("default"))) void avdet_add_media_commands(CLI::App* app) {
  avdet::cli::AddSynthCommand(*app);
  avdet::cli::AddAudioCommands(*app);
  avdet::cli::AddBaselineCommands(*app);
  avdet::cli::AddTablesCommands(*app);
  avdet::cli::AddDrawCommand(*app);
  avdet::cli::AddReportCommand(*app);
}
