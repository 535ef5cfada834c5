// avdet heuristic, avdet noise, avdet snr-sweep: the paper's volume
// heuristic, white noise at a given SNR, and Fig. 4's SNR sweep.
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

#include "avdet/audio/heuristic.h"
#include "avdet/audio/noise.h"
#include "avdet/audio/snr_sweep.h"
#include "avdet/audio/volume.h"
#include "avdet/cli/commands.h"
#include "avdet/core/error.h"
#include "avdet/io/atomic_file.h"
#include "avdet/io/coco_reader.h"
#include "avdet/io/ground_truth_reader.h"
#include "avdet/io/output_files.h"
#include "avdet/metrics/evaluation.h"
#include "avdet/report/plot.h"

namespace avdet::cli {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

Json OrNull(const std::optional<double>& v) { return v ? Json(*v) : Json(nullptr); }

std::string Percent(const std::optional<double>& v) {
  if (!v) return "n/a";
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.1f%%", 100 * *v);
  return buf;
}

// Options shared by the heuristic and the sweep.
struct AudioInputArgs {
  std::string dataset;   // train layout
  std::string audio;     // or one recording
  std::string frames;
  std::string labels;
  int labels_base = 0;
  double window_s = 1.0;
  std::string measure = "rms";
  std::vector<int> channels;
  std::string timestamp_unit = "auto";
  double fps = 0;
  double offset_s = 0;
  double positive = 0.15, negative = 0.15;
};

void AddAudioInputOptions(CLI::App* cmd, AudioInputArgs* a) {
  cmd->add_option("--dataset", a->dataset, "a dataset in the train layout: <scene>.wav, <scene>/eval/cam0_rectified, labels.txt");
  cmd->add_option("--audio", a->audio, "one recording (any format libsndfile reads)");
  cmd->add_option("--frames", a->frames, "its images, named img_<number>_<timestamp>");
  cmd->add_option("--labels", a->labels, "its labels.txt (runs of images with a moving vehicle)");
  cmd->add_option("--labels-base", a->labels_base, "index of the first image in labels.txt (0 or 1)")
      ->check(CLI::IsMember({0, 1}))
      ->capture_default_str();
  cmd->add_option("--window", a->window_s, "audio window per image, seconds, centred on the image time")
      ->check(FiniteIn(1e-3, kMaxAudioWindowS))
      ->capture_default_str();
  cmd->add_option("--measure", a->measure, "volume measure per channel: rms, mean-abs or peak")
      ->check(CLI::IsMember({"rms", "mean-abs", "peak"}))
      ->capture_default_str();
  cmd->add_option("--channels", a->channels, "0-based channels to average (default: all)")->delimiter(',');
  cmd->add_option("--timestamp-unit", a->timestamp_unit, "unit of the name's timestamp: auto, s, ms, us, ns")
      ->check(CLI::IsMember({"auto", "s", "ms", "us", "ns"}))
      ->capture_default_str();
  cmd->add_option("--fps", a->fps, "image times from the numbers at this frame rate instead of the timestamps")
      ->check(FiniteIn(1e-3, 1e6));
  cmd->add_option("--offset", a->offset_s, "seconds from the recording's start to the first image (or image 0)")
      ->check(FiniteIn(-1e7, 1e7))
      ->capture_default_str();
  cmd->add_option("--positive", a->positive, "the loudest share labelled Positive")->capture_default_str();
  cmd->add_option("--negative", a->negative, "the quietest share labelled Negative")->capture_default_str();
}

struct AudioInputs {
  std::vector<RecordingInput> recordings;
  FrameTimeOptions times;
  VolumeOptions volume;
  HeuristicOptions heuristic;
};

AudioInputs Resolve(const AudioInputArgs& a) {
  AudioInputs in;
  if (!a.dataset.empty() == !a.audio.empty()) {
    throw std::invalid_argument("give either --dataset DIR or --audio FILE --frames DIR");
  }
  if (!a.dataset.empty()) {
    in.recordings = FindRecordings(a.dataset);
    for (RecordingInput& r : in.recordings) r.labels_base = a.labels_base;
  } else {
    if (a.frames.empty()) throw std::invalid_argument("--audio needs --frames DIR");
    in.recordings.push_back(RecordingInput{fs::path(a.audio).stem().string(), a.audio, a.frames, a.labels, a.labels_base});
  }
  in.times.unit = *TimestampUnitFromName(a.timestamp_unit);
  in.times.frame_rate = a.fps;
  in.times.offset_s = a.offset_s;
  in.volume.window_s = a.window_s;
  in.volume.measure = *VolumeMeasureFromName(a.measure);
  in.volume.channels = a.channels;
  in.heuristic.positive_fraction = a.positive;
  in.heuristic.negative_fraction = a.negative;
  std::string error;
  if (!in.heuristic.IsValid(&error)) throw std::invalid_argument(error);
  return in;
}

Json PrecisionJson(const HeuristicPrecision& p) {
  return {{"positive", OrNull(p.positive)}, {"negative", OrNull(p.negative)}, {"overall", OrNull(p.overall)},
          {"positive_correct", p.positive_correct}, {"positive_total", p.positive_total},
          {"negative_correct", p.negative_correct}, {"negative_total", p.negative_total}};
}

// ---------------------------------------------------------------- heuristic

struct HeuristicArgs {
  AudioInputArgs input;
  std::string out;
};

void RunHeuristicCommand(const HeuristicArgs& args) {
  const AudioInputs in = Resolve(args.input);
  RefuseOutputOverInput(args.out, {args.input.dataset, args.input.audio, args.input.frames, args.input.labels});
  // Every file goes into a temporary folder that replaces --out at the end.
  OutputFolder folder(args.out, "heuristic");
  const std::string& work = folder.work();
  Json recordings = Json::array();
  std::vector<HeuristicPrecision> parts;
  std::string table;  // printed once every recording is done
  for (const RecordingInput& input : in.recordings) {
    const RecordingHeuristic r = RunHeuristic(input, in.times, in.volume, in.heuristic);
    std::ostringstream csv;
    csv << "image,time_s,volume,volume_ratio,label\n";
    Json images = Json::array();
    for (size_t i = 0; i < r.ratio.size(); ++i) {
      const std::string_view label = HeuristicLabelName(r.classification.labels[i]);
      char line[256];
      std::snprintf(line, sizeof(line), "%s,%.6f,%.9g,%.9g,%s\n", r.image_names[i].c_str(), r.times_s[i],
                    r.volumes.volume[i], r.ratio[i], std::string(label).c_str());
      csv << line;
      images.push_back({{"image", r.image_names[i]}, {"time_s", r.times_s[i]}, {"volume", r.volumes.volume[i]},
                        {"volume_ratio", r.ratio[i]}, {"label", label}});
    }
    WriteFileAtomically((fs::path(work) / (r.name + ".heuristic.csv")).string(), csv.str());
    // Fig. 3: V/V0 over the time steps, with both thresholds.
    PlotSpec plot;
    plot.title = r.name + ": channel-averaged volume over its maximum magnitude";
    plot.x_label = "Timestep";
    plot.y_label = "V/V#d0#u";
    plot.x_min = 0;
    plot.x_max = static_cast<double>(std::max<size_t>(1, r.ratio.size()));
    double top = 0;
    PlotSeries series{"V/V0", {}, {}, 0, 0, 255};
    for (size_t i = 0; i < r.ratio.size(); ++i) {
      series.x.push_back(static_cast<double>(i + 1));
      series.y.push_back(r.ratio[i]);
      top = std::max(top, r.ratio[i]);
    }
    plot.y_max = top > 0 ? top * 1.15 : 1.0;
    plot.series.push_back(series);
    plot.legend = false;
    if (r.classification.positive_threshold) plot.hlines.push_back({*r.classification.positive_threshold, "Positive"});
    if (r.classification.negative_threshold) plot.hlines.push_back({*r.classification.negative_threshold, "Negative"});
    WritePlot(plot, (fs::path(work) / (r.name + ".volume.png")).string(),
              (fs::path(work) / (r.name + ".volume.svg")).string());
    Json rec = {{"name", r.name}, {"audio", r.audio_path}, {"images", r.ratio.size()},
                {"max_magnitude", r.volumes.max_magnitude},
                {"positive_threshold", OrNull(r.classification.positive_threshold)},
                {"negative_threshold", OrNull(r.classification.negative_threshold)},
                {"num_positive", r.classification.num_positive}, {"num_negative", r.classification.num_negative},
                {"precision", r.precision ? PrecisionJson(*r.precision) : Json(nullptr)}, {"per_image", images}};
    recordings.push_back(rec);
    if (r.precision) parts.push_back(*r.precision);
    char row[256];
    std::snprintf(row, sizeof(row), "%-22s %7zu %9.4f %9s %9s %9s\n", r.name.c_str(), r.ratio.size(),
                  r.volumes.max_magnitude, r.precision ? Percent(r.precision->positive).c_str() : "-",
                  r.precision ? Percent(r.precision->negative).c_str() : "-",
                  r.precision ? Percent(r.precision->overall).c_str() : "-");
    table += row;
  }
  Json summary = {{"options", {{"window_s", in.volume.window_s}, {"measure", VolumeMeasureName(in.volume.measure)},
                               {"positive_fraction", in.heuristic.positive_fraction},
                               {"negative_fraction", in.heuristic.negative_fraction},
                               {"tie_rule", "ties at a boundary go to the earlier image"}}},
                  {"overall", parts.empty() ? Json(nullptr) : PrecisionJson(Combine(parts))},
                  {"recordings", recordings}};
  WriteFileAtomically((fs::path(work) / "heuristic.json").string(), summary.dump(1) + "\n");
  folder.Commit();
  std::printf("%-22s %7s %9s %9s %9s %9s\n%s", "recording", "images", "V0", "positive", "negative", "overall",
              table.c_str());
  if (!parts.empty()) {
    const HeuristicPrecision all = Combine(parts);
    std::printf("%-22s %7s %9s %9s %9s %9s\n", "all", "", "", Percent(all.positive).c_str(),
                Percent(all.negative).c_str(), Percent(all.overall).c_str());
  }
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
  const AudioInputs in = Resolve(args.input);
  SweepOptions sweep;
  sweep.snr_db.clear();
  for (const std::string& s : args.snrs) sweep.snr_db.push_back(ParseSnr(s));
  sweep.seeds = args.seeds;
  sweep.seed = args.seed;
  if (args.seeds < 1) throw std::invalid_argument("--seeds must be >= 1");
  // AP@0.1 of a model trained at each SNR, where given.
  std::map<std::string, double> ap;  // by SNR text as given ("none" for no noise)
  if (!args.predictions.empty()) {
    if (args.gt.empty()) throw std::invalid_argument("--predictions needs --gt");
    const GroundTruthSet gt = ReadGroundTruth(args.gt);
    EvaluationOptions eval;
    eval.iou_thresholds = {0.1};
    eval.keep_curves = false;
    for (const std::string& spec : args.predictions) {
      const size_t eq = spec.find('=');
      if (eq == std::string::npos) throw std::invalid_argument("--predictions expects SNR=FILE, got " + spec);
      const std::optional<double> snr = ParseSnr(spec.substr(0, eq));
      if (std::find(sweep.snr_db.begin(), sweep.snr_db.end(), snr) == sweep.snr_db.end()) {
        throw std::invalid_argument("--predictions " + spec + ": the sweep has no SNR " + spec.substr(0, eq) +
                                    " (give it in --snr)");
      }
      const PredictionSet preds = ReadCocoResults(spec.substr(eq + 1), gt);
      const EvaluationResult r = Evaluate(preds, gt, {FullSplit()}, eval);
      if (r.splits[0].ap[0].ap) ap[snr ? std::to_string(*snr) : "none"] = *r.splits[0].ap[0].ap;
    }
  }
  std::vector<std::string> inputs = {args.input.dataset, args.input.audio, args.input.frames, args.input.labels, args.gt};
  for (const std::string& spec : args.predictions) inputs.push_back(spec.substr(spec.find('=') + 1));
  RefuseOutputOverInput(args.out, inputs);
  OutputFolder folder(args.out, "snr-sweep");
  const std::vector<SweepPoint> points = RunSnrSweep(in.recordings, in.times, in.volume, in.heuristic, sweep);
  std::ostringstream csv;
  csv << "snr_db,seeds,precision_mean,precision_std,positive_mean,negative_mean,ap_at_0.1\n";
  Json rows = Json::array();
  PlotSpec plot;
  plot.title = "Label heuristic precision and AP@0.1 under white noise";
  plot.x_label = "SNR / dB";
  plot.y_label = "Precision, AP@0.1";
  plot.y_min = 0;
  plot.y_max = 1;
  PlotSeries precision{"Label Heuristic Precision", {}, {}, 220, 0, 0, 5};
  PlotSeries ap_series{"AV-Det AP@0.1", {}, {}, 0, 0, 220, 17};
  double x_min = 1e300, x_max = -1e300;
  std::printf("%8s %6s %10s %8s %10s %10s %8s\n", "SNR dB", "seeds", "precision", "spread", "positive", "negative", "AP@0.1");
  for (const SweepPoint& p : points) {
    const std::string key = p.snr_db ? std::to_string(*p.snr_db) : "none";
    const auto it = ap.find(key);
    const std::optional<double> ap_value = it == ap.end() ? std::nullopt : std::optional<double>(it->second);
    char line[256];
    std::snprintf(line, sizeof(line), "%s,%zu,%s,%s,%s,%s,%s\n",
                  p.snr_db ? std::to_string(*p.snr_db).c_str() : "none", p.per_seed.size(),
                  p.mean ? std::to_string(*p.mean).c_str() : "", p.stddev ? std::to_string(*p.stddev).c_str() : "",
                  p.positive_mean ? std::to_string(*p.positive_mean).c_str() : "",
                  p.negative_mean ? std::to_string(*p.negative_mean).c_str() : "",
                  ap_value ? std::to_string(*ap_value).c_str() : "");
    csv << line;
    Json seeds = Json::array();
    for (const HeuristicPrecision& h : p.per_seed) seeds.push_back(PrecisionJson(h));
    rows.push_back({{"snr_db", p.snr_db ? Json(*p.snr_db) : Json("none")}, {"precision_mean", OrNull(p.mean)},
                    {"precision_std", OrNull(p.stddev)}, {"positive_mean", OrNull(p.positive_mean)},
                    {"negative_mean", OrNull(p.negative_mean)}, {"ap_at_0.1", OrNull(ap_value)}, {"per_seed", seeds}});
    std::printf("%8s %6zu %10s %8.4f %10s %10s %8s\n", p.snr_db ? std::to_string(static_cast<int>(*p.snr_db)).c_str() : "none",
                p.per_seed.size(), Percent(p.mean).c_str(), p.stddev.value_or(0), Percent(p.positive_mean).c_str(),
                Percent(p.negative_mean).c_str(), ap_value ? std::to_string(*ap_value).substr(0, 6).c_str() : "-");
    if (!p.snr_db) {
      if (p.mean) plot.hlines.push_back({*p.mean, "no noise"});
      continue;
    }
    x_min = std::min(x_min, *p.snr_db);
    x_max = std::max(x_max, *p.snr_db);
    if (p.mean) {
      precision.x.push_back(*p.snr_db);
      precision.y.push_back(*p.mean);
    }
    if (ap_value) {
      ap_series.x.push_back(*p.snr_db);
      ap_series.y.push_back(*ap_value);
    }
  }
  plot.x_min = x_min <= x_max ? x_min : 0;
  plot.x_max = x_min < x_max ? x_max : plot.x_min + 1;
  plot.series.push_back(precision);
  if (!ap_series.x.empty()) plot.series.push_back(ap_series);
  const fs::path out(folder.work());
  WriteFileAtomically((out / "snr_sweep.csv").string(), csv.str());
  Json doc = {{"noise", "white Gaussian, sigma^2 = channel power / 10^(SNR/10), power over the whole recording"},
              {"seeds", args.seeds}, {"seed", args.seed},
              {"heuristic", {{"positive_fraction", in.heuristic.positive_fraction},
                             {"negative_fraction", in.heuristic.negative_fraction},
                             {"window_s", in.volume.window_s}, {"measure", VolumeMeasureName(in.volume.measure)}}},
              {"points", rows}};
  WriteFileAtomically((out / "snr_sweep.json").string(), doc.dump(1) + "\n");
  WritePlot(plot, (out / "snr_curve.png").string(), (out / "snr_curve.svg").string());
  WriteFileAtomically((out / "snr_curve.tex").string(), PgfplotsCode(plot));
  folder.Commit();
  std::printf("wrote %s (snr_sweep.csv, snr_sweep.json, snr_curve.png/.svg/.tex)\n", args.out.c_str());
}

}  // namespace

void AddAudioCommands(CLI::App& app) {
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
    cmd->add_option("--predictions", args->predictions, "SNR=FILE: predictions of a model trained at that SNR");
    cmd->add_option("--gt", args->gt, "ground truth for --predictions (VOC directory or COCO JSON)");
    cmd->add_option("--out", args->out, "output directory")->required();
    cmd->callback([args] { RunSweepCommand(*args); });
  }
}

}  // namespace avdet::cli
