#include "avdet/pipelines/spectrograms.h"

#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>

#include "avdet/audio/heuristic.h"
#include "avdet/audio/snippets.h"
#include "avdet/core/error.h"
#include "avdet/io/audio_file.h"
#include "avdet/io/output_files.h"

namespace avdet {
namespace {

namespace fs = std::filesystem;

}  // namespace

bool SpectrogramJobOptions::IsValid(std::string* error) const {
  if (dataset.empty()) return Invalid(error, "a dataset in the train layout is required (--dataset)");
  for (size_t i = 0; i < channels.size(); ++i) {
    const int k = channels[i];
    if (k < 0 || k >= kMaxChannels) return Invalid(error, "channel " + std::to_string(k) + ": expected 0 to 255");
    for (size_t j = 0; j < i; ++j) {
      if (channels[j] == k) return Invalid(error, "--channels: channel " + std::to_string(k) + " is given twice");
    }
  }
  // The folders' names must give the window back exactly.
  if (spectrogram.window_s > 0 && !SnippetWindowName(spectrogram.window_s)) {
    char window[32];
    std::snprintf(window, sizeof window, "%.17g", spectrogram.window_s);
    return Invalid(error, std::string("--window ") + window + ": not a decimal of at most " +
                              std::to_string(kSnippetWindowPlaces) +
                              " places, which the snippet folders' names could not give back exactly");
  }
  return spectrogram.IsValid(error) && times.IsValid(error);
}

SpectrogramJobResult RunSpectrogramJob(const SpectrogramJobOptions& options,
                                       const std::function<void(size_t, size_t)>& progress) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  const std::vector<RecordingInput> recordings = FindRecordings(options.dataset);
  // Every input is checked before anything is written.
  struct Planned {
    RecordingInput input;
    std::vector<Frame> frames;
    std::vector<double> times;
    std::vector<int> channels;
    std::vector<std::string> spec_dirs, wav_dirs;  // parallel to channels (wav_dirs empty without wav)
  };
  std::vector<Planned> plan;
  size_t total = 0;
  for (const RecordingInput& r : recordings) {
    Planned p{r, ListFrames(r.frames_dir), {}, options.channels, {}, {}};
    p.times = FrameTimes(p.frames, options.times, r.frames_dir);
    AudioReader reader(r.audio_path);
    if (p.channels.empty()) {
      for (int k = 0; k < reader.channels(); ++k) p.channels.push_back(k);
    }
    for (const int k : p.channels) {
      if (k >= reader.channels()) {
        throw InputError(r.audio_path, "", "has " + std::to_string(reader.channels()) + " channel(s); channel " +
                                               std::to_string(k) + " was asked for");
      }
    }
    // An image time outside the recording would give a snippet of zeros.
    std::vector<std::string> stems;
    for (const Frame& f : p.frames) stems.push_back(f.stem);
    CheckSnippetTimes(reader, p.times, SnippetFrames(options.spectrogram, reader.sample_rate()), &stems);
    const fs::path eval = fs::path(r.frames_dir).parent_path();
    for (const int k : p.channels) {
      p.spec_dirs.push_back((eval / SnippetFolderName("spec", k, options.spectrogram.window_s)).string());
      if (options.wav) p.wav_dirs.push_back((eval / SnippetFolderName("wav", k, options.spectrogram.window_s)).string());
    }
    for (const std::vector<std::string>* dirs : {&p.spec_dirs, &p.wav_dirs}) {
      for (const std::string& d : *dirs) RefuseForeignFolder(d);
    }
    total += p.frames.size();
    plan.push_back(std::move(p));
  }
  SpectrogramJobResult result;
  size_t done = 0;
  for (const Planned& p : plan) {
    AudioReader reader(p.input.audio_path);
    std::vector<std::unique_ptr<OutputFolder>> spec, wav;
    for (const std::string& d : p.spec_dirs) spec.push_back(std::make_unique<OutputFolder>(d, "spectrograms"));
    for (const std::string& d : p.wav_dirs) wav.push_back(std::make_unique<OutputFolder>(d, "spectrograms"));
    const int rate = reader.sample_rate();
    const size_t c = static_cast<size_t>(reader.channels());
    const int64_t n = SnippetFrames(options.spectrogram, rate);
    std::vector<float> mono(static_cast<size_t>(n));
    ForEachSnippet(reader, p.times, n, nullptr, [&](size_t i, const std::vector<float>& snippet) {
      for (size_t j = 0; j < p.channels.size(); ++j) {
        for (int64_t s = 0; s < n; ++s) mono[static_cast<size_t>(s)] = snippet[static_cast<size_t>(s) * c + static_cast<size_t>(p.channels[j])];
        const std::string png = (fs::path(spec[j]->work()) / (p.frames[i].stem + ".png")).string();
        WriteSpectrogramPng(png, SpectrogramImage(mono, options.spectrogram));
        ++result.files;
        if (options.wav) {
          AudioWriter writer((fs::path(wav[j]->work()) / (p.frames[i].stem + ".wav")).string(),
                             AudioFormat{rate, 1, SampleEncoding::kFloat32}, n);
          writer.Write(mono.data(), n);
          writer.Close();
          ++result.files;
        }
      }
      ++done;
      if (progress && (done % 32 == 0 || done == total)) progress(done, total);
    });
    for (auto& f : spec) {
      f->Commit();
      result.folders.push_back(f->path());
    }
    for (auto& f : wav) {
      f->Commit();
      result.folders.push_back(f->path());
    }
    ++result.recordings;
    result.images += p.frames.size();
  }
  return result;
}

std::vector<synth::SceneSummary> WriteSyntheticDatasetWithSnippets(
    const synth::DatasetOptions& dataset, const SpectrogramJobOptions& snippets,
    const std::function<void(const std::string&)>& progress) {
  SpectrogramJobOptions probe = snippets;
  probe.dataset = dataset.out_dir;
  if (std::string error; !probe.IsValid(&error)) throw std::invalid_argument(error);
  return synth::WriteSyntheticDataset(dataset, progress, [&](const std::string& root) {
    SpectrogramJobOptions o = snippets;
    o.dataset = (fs::path(root) / "train").string();
    const SpectrogramJobResult r = RunSpectrogramJob(o);
    if (progress) {
      progress("spectrogram snippets written: " + std::to_string(r.files) + " files for " + std::to_string(r.images) +
               " images");
    }
  });
}

}  // namespace avdet
