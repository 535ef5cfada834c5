// avdet heuristic, avdet noise, avdet snr-sweep, avdet spectrograms: the
// paper's volume heuristic, white noise at a given SNR, Fig. 4's SNR sweep
// and the per-image spectrograms. The jobs are pipelines/heuristic.h,
// pipelines/snr_sweep.h and pipelines/spectrograms.h.
#include <cstdio>
#include <iostream>
#include <memory>

#include "avdet/audio/noise.h"
#include "avdet/audio/spectrogram.h"
#include "avdet/cli/commands.h"
#include "avdet/pipelines/heuristic.h"
#include "avdet/pipelines/snr_sweep.h"
#include "avdet/pipelines/spectrograms.h"
#include "avdet/report/heuristic_report.h"

namespace avdet::cli {
namespace {

// What the command line says about the recordings, before it becomes
// AudioInputOptions (the enumerations are parsed from their names).
struct AudioInputArgs {
  AudioInputOptions options;
  std::string measure = "rms";
  std::string timestamp_unit = "auto";
};

void AddAudioInputOptions(CLI::App* cmd, AudioInputArgs* a) {
  AudioInputOptions& o = a->options;
  cmd->add_option("--dataset", o.dataset, "a dataset in the train layout: <scene>.wav, <scene>/eval/cam0_rectified, labels.txt");
  cmd->add_option("--audio", o.audio, "one recording (any format libsndfile reads)");
  cmd->add_option("--frames", o.frames, "its images, named img_<number>_<timestamp>");
  cmd->add_option("--labels", o.labels, "its labels.txt (runs of images with a moving vehicle)");
  cmd->add_option("--labels-base", o.labels_base, "index of the first image in labels.txt (0 or 1)")
      ->check(CLI::IsMember({0, 1}))
      ->capture_default_str();
  cmd->add_option("--window", o.volume.window_s, "audio window per image, seconds, centred on the image time")
      ->check(FiniteIn(1e-3, kMaxAudioWindowS))
      ->capture_default_str();
  cmd->add_option("--measure", a->measure, "volume measure per channel: rms, mean-abs or peak")
      ->check(CLI::IsMember({"rms", "mean-abs", "peak"}))
      ->capture_default_str();
  cmd->add_option("--channels", o.volume.channels, "0-based channels to average (default: all)")->delimiter(',');
  AddFrameTimeOptions(cmd, &o.times, &a->timestamp_unit);
  cmd->add_option("--positive", o.heuristic.positive_fraction, "the loudest share labelled Positive")->capture_default_str();
  cmd->add_option("--negative", o.heuristic.negative_fraction, "the quietest share labelled Negative")->capture_default_str();
}

AudioInputOptions Options(const AudioInputArgs& a) {
  AudioInputOptions o = a.options;
  o.times.unit = *TimestampUnitFromName(a.timestamp_unit);
  o.volume.measure = *VolumeMeasureFromName(a.measure);
  return o;
}

// ---------------------------------------------------------------- heuristic

struct HeuristicArgs {
  AudioInputArgs input;
  std::string out;
};

void RunHeuristicCommand(const HeuristicArgs& args) {
  HeuristicJobOptions options;
  options.input = Options(args.input);
  options.out = args.out;
  const HeuristicJobResult result = RunHeuristicJob(options);
  std::cout << RenderHeuristicTable(result);
  std::printf("wrote %s (heuristic.json, per recording .heuristic.csv and .volume.png/.svg)\n", args.out.c_str());
}

// -------------------------------------------------------------------- noise

struct NoiseArgs {
  std::string in, out;
  NoiseOptions options;
};

void RunNoiseCommand(const NoiseArgs& args) {
  const NoiseReport r = AddNoiseToFile(args.in, args.out, args.options);
  std::printf("wrote %s: white Gaussian noise at %g dB SNR (seed %llu, %s signal power)\n", args.out.c_str(),
              args.options.snr_db, static_cast<unsigned long long>(args.options.seed),
              args.options.window_s > 0 ? "per-window" : "whole-recording");
  for (size_t c = 0; c < r.signal_power.size(); ++c) {
    std::printf("  channel %zu: signal power %.6g, noise sigma %.6g\n", c, r.signal_power[c], r.noise_sigma[c]);
  }
  if (r.clipped_samples > 0) {
    std::printf("  %lld samples clipped to the integer format's range (write float to avoid it)\n",
                static_cast<long long>(r.clipped_samples));
  }
}

// ---------------------------------------------------------------- snr-sweep

struct SweepArgs {
  AudioInputArgs input;
  std::vector<std::string> snrs = {"0", "20", "40", "60", "80", "none"};
  int seeds = 3;
  uint64_t seed = 1;
  std::vector<std::string> predictions;  // SNR=FILE
  std::string gt;
  std::string out;
};

std::optional<double> ParseSnr(const std::string& s) {
  if (s == "none" || s == "inf") return std::nullopt;
  size_t used = 0;
  double v = 0;
  try {
    v = std::stod(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != s.size() || !(v >= kMinSnrDb && v <= kMaxSnrDb)) {
    throw std::invalid_argument("--snr: \"" + s + "\" is not an SNR in dB from " + std::to_string(int(kMinSnrDb)) +
                                " to " + std::to_string(int(kMaxSnrDb)) + " (or \"none\")");
  }
  return v;
}

void RunSweepCommand(const SweepArgs& args) {
  SnrSweepJobOptions options;
  options.input = Options(args.input);
  options.sweep.snr_db.clear();
  for (const std::string& s : args.snrs) options.sweep.snr_db.push_back(ParseSnr(s));
  options.sweep.seeds = args.seeds;
  options.sweep.seed = args.seed;
  for (const std::string& spec : args.predictions) {
    const size_t eq = spec.find('=');
    if (eq == std::string::npos) throw std::invalid_argument("--predictions expects SNR=FILE, got " + spec);
    options.predictions.emplace_back(ParseSnr(spec.substr(0, eq)), spec.substr(eq + 1));
  }
  options.gt = args.gt;
  options.out = args.out;
  const SnrSweepJobResult result = RunSnrSweepJob(options);
  std::cout << RenderSnrSweepTable(result);
  std::printf("wrote %s (snr_sweep.csv, snr_sweep.json, snr_curve.png/.svg/.tex)\n", args.out.c_str());
}

// ------------------------------------------------------------- spectrograms

struct SpectrogramArgs {
  SpectrogramJobOptions options;
  std::string timestamp_unit = "auto";
  bool quiet = false;
};

void RunSpectrogramCommand(const SpectrogramArgs& args) {
  SpectrogramJobOptions options = args.options;
  options.times.unit = *TimestampUnitFromName(args.timestamp_unit);
  auto progress = [&](size_t done, size_t total) {
    if (!args.quiet) std::fprintf(stderr, "\rspectrograms: %zu / %zu images", done, total);
    if (!args.quiet && done == total) std::fprintf(stderr, "\n");
  };
  const SpectrogramJobResult r = RunSpectrogramJob(options, progress);
  std::printf("wrote %zu files for %zu images of %zu recording(s) into %zu folders (<scene>/eval/spec<k>-%s%s)\n",
              r.files, r.images, r.recordings, r.folders.size(),
              SnippetWindowName(options.spectrogram.window_s).value_or("?").c_str(), options.wav ? ", wav<k>" : "");
}

}  // namespace

void AddAudioCommands(CLI::App& app) {
  {
    auto args = std::make_shared<SpectrogramArgs>();
    SpectrogramJobOptions& o = args->options;
    CLI::App* cmd = app.add_subcommand("spectrograms", "per-image spectrogram and waveform snippets in the published layout");
    cmd->add_option("--dataset", o.dataset, "a dataset in the train layout: <scene>.wav, <scene>/eval/cam0_rectified")
        ->required();
    cmd->add_option("--window", o.spectrogram.window_s, "seconds of audio per image, centred on its time")
        ->check(FiniteIn(1e-3, 60))
        ->capture_default_str();
    cmd->add_option("--bins", o.spectrogram.frequency_bins, "frequency bins (rows)")->capture_default_str();
    cmd->add_option("--frames", o.spectrogram.time_frames, "time frames (columns)")->capture_default_str();
    cmd->add_option("--fft", o.spectrogram.fft_size, "samples per frame (Hann window; even)")->capture_default_str();
    cmd->add_option("--floor-db", o.spectrogram.floor_db, "the level mapped to 0 (0 dB maps to 65535)")
        ->check(FiniteIn(-400, -1e-3))
        ->capture_default_str();
    cmd->add_option("--channels", o.channels, "0-based microphones (default: all)")->delimiter(',');
    AddFrameTimeOptions(cmd, &o.times, &args->timestamp_unit);
    cmd->add_flag("!--no-wav", o.wav, "write the spectrograms only");
    cmd->add_flag("--quiet", args->quiet, "no progress line");
    cmd->callback([args] { RunSpectrogramCommand(*args); });
  }
  {
    auto args = std::make_shared<HeuristicArgs>();
    CLI::App* cmd = app.add_subcommand("heuristic", "label image/audio pairs by loudness (Positive, Negative, Inconclusive)");
    AddAudioInputOptions(cmd, &args->input);
    cmd->add_option("--out", args->out, "output directory")->required();
    cmd->callback([args] { RunHeuristicCommand(*args); });
  }
  {
    auto args = std::make_shared<NoiseArgs>();
    CLI::App* cmd = app.add_subcommand("noise", "add white Gaussian noise at a given SNR to a recording");
    cmd->add_option("in", args->in, "input recording")->required();
    cmd->add_option("out", args->out, "output recording (never the input)")->required();
    cmd->add_option("--snr", args->options.snr_db, "signal-to-noise ratio in dB")
        ->check(FiniteIn(kMinSnrDb, kMaxSnrDb))
        ->required();
    cmd->add_option("--seed", args->options.seed, "random seed")->check(Seed())->capture_default_str();
    cmd->add_option("--per-window", args->options.window_s,
                    "measure the signal power over windows of this many seconds instead of the whole recording")
        ->check(FiniteIn(1e-3, kMaxPowerWindowS));
    cmd->callback([args] { RunNoiseCommand(*args); });
  }
  {
    auto args = std::make_shared<SweepArgs>();
    CLI::App* cmd = app.add_subcommand("snr-sweep", "the heuristic's precision (and AP@0.1) over SNRs, as Fig. 4");
    AddAudioInputOptions(cmd, &args->input);
    cmd->add_option("--snr", args->snrs, "SNRs in dB, comma separated; 'none' for no noise")
        ->delimiter(',')
        ->capture_default_str();
    cmd->add_option("--seeds", args->seeds, "noise seeds per SNR")->capture_default_str();
    cmd->add_option("--seed", args->seed, "base seed")->check(Seed())->capture_default_str();
    cmd->add_option("--predictions", args->predictions, "SNR=FILE: predictions of a model trained at that SNR")
        ->type_name("SNR=FILE");
    cmd->add_option("--gt", args->gt, "ground truth for --predictions (VOC directory or COCO JSON)");
    cmd->add_option("--out", args->out, "output directory")->required();
    cmd->callback([args] { RunSweepCommand(*args); });
  }
}

}  // namespace avdet::cli
