#include "avdet/models/pairs.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>
#include <stdexcept>

#include "avdet/audio/gcc_phat.h"
#include "avdet/audio/noise.h"
#include "avdet/audio/snippets.h"
#include "avdet/baselines/frame_source.h"
#include "avdet/core/dataset.h"
#include "avdet/core/error.h"
#include "avdet/core/random.h"
#include "avdet/io/image_decode.h"
#include "avdet/io/image_size.h"
#include "avdet/io/labels_reader.h"

namespace avdet::models {
namespace {

namespace fs = std::filesystem;

bool InRange(int v, int lo, int hi) { return v >= lo && v <= hi; }

// The train directory and the test directory ("" without one) of `dataset`.
void Locate(const std::string& dataset, std::string* train, std::string* test) {
  std::error_code ec;
  if (!fs::is_directory(dataset, ec)) {
    throw InputError(dataset, "", "expected a dataset directory (train/ and test/, or <scene>.wav with <scene>/eval/)");
  }
  if (fs::is_directory(fs::path(dataset) / "train", ec)) {
    *train = (fs::path(dataset) / "train").string();
    *test = fs::is_directory(fs::path(dataset) / "test", ec) ? (fs::path(dataset) / "test").string() : "";
  } else {
    *train = dataset;
    *test = "";
  }
}

// The test images of `scene` by stem (none when there is no such folder).
std::map<std::string, std::string> TestStems(const std::string& test, const std::string& scene) {
  std::map<std::string, std::string> out;
  std::error_code ec;
  const fs::path dir = fs::path(test) / scene;
  if (test.empty() || !fs::is_directory(dir, ec)) return out;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.is_regular_file() && IsFrameImage(e.path().string())) out[e.path().stem().string()] = e.path().string();
  }
  return out;
}

void AppendImage(const std::string& path, const InputOptions& in, std::vector<float>* out, PairSet* set) {
  if (!out) {  // the size alone, from the file's header
    const ImageSize size = ReadImageSize(path);
    set->widths.push_back(size.width);
    set->heights.push_back(size.height);
    return;
  }
  const cv::Mat bgr = baselines::ReadFrame(path);
  set->widths.push_back(bgr.cols);
  set->heights.push_back(bgr.rows);
  cv::Mat small;
  cv::resize(bgr, small, cv::Size(in.image_width, in.image_height), 0, 0, cv::INTER_AREA);
  const size_t plane = static_cast<size_t>(in.image_width) * in.image_height;
  const size_t at = out->size();
  out->resize(at + 3 * plane);
  for (int y = 0; y < small.rows; ++y) {
    const cv::Vec3b* row = small.ptr<cv::Vec3b>(y);
    for (int x = 0; x < small.cols; ++x) {
      const size_t i = static_cast<size_t>(y) * in.image_width + x;
      for (int c = 0; c < 3; ++c) {  // RGB from BGR
        (*out)[at + static_cast<size_t>(c) * plane + i] = (row[x][2 - c] / 255.f - 0.5f) / 0.25f;
      }
    }
  }
}

void AppendSpectrogram(const cv::Mat& spec16, const InputOptions& in, std::vector<float>* out) {
  cv::Mat f, small;
  spec16.convertTo(f, CV_32F, 1.0 / 65535.0);
  cv::resize(f, small, cv::Size(in.spec_frames, in.spec_bins), 0, 0, cv::INTER_AREA);
  for (int y = 0; y < small.rows; ++y) {
    const float* row = small.ptr<float>(y);
    out->insert(out->end(), row, row + small.cols);
  }
}

// Throws InputError naming `dataset` when `count` more inputs of `set`'s
// sizes would pass kMaxPairFloats.
void CheckRoom(const PairSet& set, size_t count, bool images, bool spectra, const std::string& dataset) {
  const size_t per = (images ? set.image_floats() : 0) + (spectra ? set.spec_floats() : 0);
  const size_t have = set.images.size() + set.spectra.size();
  if (per > 0 && (count > (kMaxPairFloats - std::min(have, kMaxPairFloats)) / per)) {
    throw InputError(dataset, "", std::to_string(set.size() + count) + " inputs of " + std::to_string(per) +
                                      " floats each need more than the 4 GiB held in memory (use smaller input "
                                      "sizes or fewer frames)");
  }
}

cv::Mat ReadSnippetPng(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    throw InputError(path, "", "missing spectrogram snippet (write them with `avdet spectrograms --dataset` or "
                               "`avdet synth --spectrograms`)");
  }
  // The size from the header, bounded before the pixels are decoded.
  const ImageSize size = ReadImageSize(path);
  if (size.width > kMaxSpectrogramSide || size.height > kMaxSpectrogramSide) {
    throw InputError(path, "", "a spectrogram of " + std::to_string(size.width) + " x " + std::to_string(size.height) +
                                   " pixels; expected at most " + std::to_string(kMaxSpectrogramSide) + " per side");
  }
  const cv::Mat m = DecodeImage(path, ImageDecodeMode::kUnchanged, kMaxImagePixels);
  if (m.empty() || m.channels() != 1 || (m.depth() != CV_16U && m.depth() != CV_8U)) {
    throw InputError(path, "", "expected a grey 8- or 16-bit PNG spectrogram");
  }
  if (m.depth() == CV_8U) {
    cv::Mat w;
    m.convertTo(w, CV_16U, 257.0);
    return w;
  }
  return m;
}

// The noise of recording `rec_index` at the input's SNR (none without one):
// per channel sigma from the recording's power, the seed derived per recording.
std::optional<NoiseSpec> RecordingNoise(const RecordingInput& rec, size_t rec_index, const InputOptions& in) {
  if (!in.snr_db) return std::nullopt;
  AudioReader reader(rec.audio_path);
  NoiseSpec noise;
  for (const double p : ChannelPower(reader)) noise.sigma.push_back(NoiseSigma(p, *in.snr_db));
  noise.seed = DeriveSeed(in.noise_seed, rec_index);
  return noise;
}

// Appends the audio inputs of `frames[selected[j]]` (in order) of one
// recording: the spectrograms (the published snippets, or with `noise` or
// spectra_from_audio computed from the recording) and with GCC-PHAT the
// pairs' maps, computed from the recording.
void AppendSpectra(const RecordingInput& rec, const std::optional<NoiseSpec>& noise, const std::vector<Frame>& frames,
                   const std::vector<double>& times, const std::vector<size_t>& selected, const InputOptions& in,
                   std::vector<float>* out) {
  const SpectrogramOptions sopt;
  const size_t plane = static_cast<size_t>(in.spec_bins) * in.spec_frames;
  const size_t spec_planes = in.channels.size();
  const size_t per = in.audio_channels() * plane;
  const bool gcc = in.audio_features == AudioFeatures::kGccPhat;
  const bool spectra_from_audio = noise || in.spectra_from_audio;
  const size_t at = out->size();
  out->resize(at + selected.size() * per);
  std::vector<float> one;
  if (!spectra_from_audio) {
    const fs::path eval = fs::path(rec.frames_dir).parent_path();
    for (size_t j = 0; j < selected.size(); ++j) {
      one.clear();
      for (const int k : in.channels) {
        const fs::path png = eval / SnippetFolderName("spec", k, sopt.window_s) / (frames[selected[j]].stem + ".png");
        AppendSpectrogram(ReadSnippetPng(png.string()), in, &one);
      }
      std::copy(one.begin(), one.end(), out->begin() + static_cast<std::ptrdiff_t>(at + j * per));
    }
    if (!gcc) return;
  }
  AudioReader reader(rec.audio_path);
  for (const int k : in.channels) {
    if (k >= reader.channels()) {
      throw InputError(rec.audio_path, "", "has " + std::to_string(reader.channels()) + " channel(s); channel " +
                                               std::to_string(k) + " was asked for");
    }
  }
  std::vector<double> centres;
  std::vector<std::string> stems;
  for (const size_t i : selected) {
    centres.push_back(times[i]);
    stems.push_back(frames[i].stem);
  }
  const size_t c = static_cast<size_t>(reader.channels());
  const int64_t n = SnippetFrames(sopt, reader.sample_rate());
  CheckSnippetTimes(reader, centres, n, &stems);  // as the heuristic: no snippet of zeros
  const GccPhatOptions gopt = GccOptionsOf(in);
  const int rate = reader.sample_rate();
  std::vector<float> mono(static_cast<size_t>(n));
  ForEachSnippet(reader, centres, n, noise ? &*noise : nullptr, [&](size_t j, const std::vector<float>& snippet) {
    const auto to = out->begin() + static_cast<std::ptrdiff_t>(at + j * per);
    if (spectra_from_audio) {
      one.clear();
      for (const int k : in.channels) {
        for (int64_t s = 0; s < n; ++s) mono[static_cast<size_t>(s)] = snippet[static_cast<size_t>(s) * c + static_cast<size_t>(k)];
        AppendSpectrogram(SpectrogramImage(mono, sopt), in, &one);
      }
      std::copy(one.begin(), one.end(), to);
    }
    if (gcc) {
      const std::vector<float> maps = GccPhatMaps(snippet, static_cast<int>(c), in.channels, rate, gopt);
      std::copy(maps.begin(), maps.end(), to + static_cast<std::ptrdiff_t>(spec_planes * plane));
    }
  });
}

}  // namespace

bool InputOptions::IsValid(std::string* error) const {
  if (channels.empty() || channels.size() > 16) return Invalid(error, "channels: expected 1 to 16 microphones");
  for (size_t i = 0; i < channels.size(); ++i) {
    if (channels[i] < 0 || channels[i] >= kMaxChannels) {
      return Invalid(error, "channel " + std::to_string(channels[i]) + ": expected 0 to " + std::to_string(kMaxChannels - 1));
    }
    for (size_t j = 0; j < i; ++j) {
      if (channels[j] == channels[i]) return Invalid(error, "channel " + std::to_string(channels[i]) + " is named twice");
    }
  }
  if (!InRange(image_width, 8, kMaxModelSide) || !InRange(image_height, 8, kMaxModelSide)) {
    return Invalid(error, "image size: expected 8 to " + std::to_string(kMaxModelSide) + " pixels per side");
  }
  if (!InRange(spec_bins, 4, kMaxModelSide) || !InRange(spec_frames, 4, kMaxModelSide)) {
    return Invalid(error, "spectrogram size: expected 4 to " + std::to_string(kMaxModelSide) + " per side");
  }
  if (snr_db && !(*snr_db >= kMinSnrDb && *snr_db <= kMaxSnrDb)) {
    return Invalid(error, "snr: expected " + std::to_string(static_cast<int>(kMinSnrDb)) + " to " +
                              std::to_string(static_cast<int>(kMaxSnrDb)) + " dB");
  }
  if (NameOf(kAudioFeatureNames, audio_features).empty()) return Invalid(error, "audio features: unknown value");
  if (audio_features == AudioFeatures::kGccPhat && channels.size() < 2) {
    return Invalid(error, "audio features gcc-phat: expected at least 2 microphones (its maps are of microphone pairs)");
  }
  if (!(gcc_max_delay_ms > 0 && gcc_max_delay_ms <= 100)) return Invalid(error, "gcc max delay: expected (0, 100] ms");
  return true;
}

size_t InputOptions::audio_channels() const {
  const size_t k = channels.size();
  return audio_features == AudioFeatures::kGccPhat && k > 0 ? k + k * (k - 1) / 2 : k;
}

GccPhatOptions GccOptionsOf(const InputOptions& input) {
  GccPhatOptions g;
  g.fft_size = SpectrogramOptions{}.fft_size;
  g.max_delay_s = input.gcc_max_delay_ms / 1000;
  g.lags = input.spec_bins;
  g.frames = input.spec_frames;
  return g;
}

bool PairSetOptions::IsValid(std::string* error) const {
  if (dataset.empty()) return Invalid(error, "a dataset is required (--dataset)");
  return input.IsValid(error) && times.IsValid(error) && volume.IsValid(error) && heuristic.IsValid(error);
}

int PairSet::positives() const { return static_cast<int>(std::count(labels.begin(), labels.end(), 1)); }

PairSet SelectChannels(const PairSet& set, const std::vector<int>& channels) {
  std::vector<size_t> from;
  for (const int k : channels) {
    const auto it = std::find(set.input.channels.begin(), set.input.channels.end(), k);
    if (it == set.input.channels.end()) {
      throw std::invalid_argument("channel " + std::to_string(k) + " is not among the set's microphones");
    }
    from.push_back(static_cast<size_t>(it - set.input.channels.begin()));
  }
  if (set.input.audio_features == AudioFeatures::kGccPhat && channels.size() < 2) {
    throw std::invalid_argument("a set with GCC-PHAT maps keeps at least 2 microphones (its maps are of pairs)");
  }
  PairSet out;
  out.input = set.input;
  out.input.channels = channels;
  out.keys = set.keys;
  out.images = set.images;
  out.labels = set.labels;
  out.widths = set.widths;
  out.heights = set.heights;
  out.recordings = set.recordings;
  if (set.spectra.empty()) return out;
  const size_t plane = static_cast<size_t>(set.input.spec_bins) * set.input.spec_frames;
  const size_t per_in = set.audio_channels() * plane;
  const size_t per_out = out.audio_channels() * plane;
  const size_t k_in = set.input.channels.size(), k_out = channels.size();
  const int lags = set.input.spec_bins, columns = set.input.spec_frames;
  out.spectra.assign(set.size() * per_out, 0.0f);
  for (size_t i = 0; i < set.size(); ++i) {
    const auto src = set.spectra.begin() + static_cast<std::ptrdiff_t>(i * per_in);
    const auto dst = out.spectra.begin() + static_cast<std::ptrdiff_t>(i * per_out);
    for (size_t c = 0; c < from.size(); ++c) {
      std::copy(src + static_cast<std::ptrdiff_t>(from[c] * plane), src + static_cast<std::ptrdiff_t>((from[c] + 1) * plane),
                dst + static_cast<std::ptrdiff_t>(c * plane));
    }
    if (set.input.audio_features != AudioFeatures::kGccPhat) continue;
    for (size_t a = 0; a < k_out; ++a) {
      for (size_t b = a + 1; b < k_out; ++b) {
        const bool reversed = from[a] > from[b];
        const size_t p_in = GccPairIndex(std::min(from[a], from[b]), std::max(from[a], from[b]), k_in);
        const auto map_in = src + static_cast<std::ptrdiff_t>((k_in + p_in) * plane);
        const auto map_out = dst + static_cast<std::ptrdiff_t>((k_out + GccPairIndex(a, b, k_out)) * plane);
        for (int r = 0; r < lags; ++r) {
          const int from_row = reversed ? lags - 1 - r : r;
          std::copy(map_in + static_cast<std::ptrdiff_t>(from_row) * columns,
                    map_in + static_cast<std::ptrdiff_t>(from_row + 1) * columns,
                    map_out + static_cast<std::ptrdiff_t>(r) * columns);
        }
      }
    }
  }
  return out;
}

PairSet ConstantAudio(const PairSet& set) {
  PairSet out = set;
  if (set.size() == 0 || set.spectra.empty()) return out;
  const size_t plane = static_cast<size_t>(set.input.spec_bins) * set.input.spec_frames;
  const size_t planes = set.spectra.size() / (set.size() * plane);
  for (size_t c = 0; c < planes; ++c) {
    double sum = 0;
    for (size_t i = 0; i < set.size(); ++i) {
      const float* v = &set.spectra[(i * planes + c) * plane];
      for (size_t k = 0; k < plane; ++k) sum += v[k];
    }
    const float mean = static_cast<float>(sum / static_cast<double>(set.size() * plane));
    for (size_t i = 0; i < set.size(); ++i) {
      std::fill_n(out.spectra.begin() + static_cast<std::ptrdiff_t>((i * planes + c) * plane), plane, mean);
    }
  }
  return out;
}

PairSet OtherRecordingsAudio(const PairSet& set) {
  // The inputs of each recording, in order, recordings by first appearance.
  std::vector<std::string> names;
  std::map<std::string, std::vector<size_t>> rows;
  for (size_t i = 0; i < set.size(); ++i) {
    const std::string rec = SceneOfKey(set.keys[i]);
    if (!rows.count(rec)) names.push_back(rec);
    rows[rec].push_back(i);
  }
  if (names.size() < 2) throw std::invalid_argument("another recording's audio needs at least two recordings");
  PairSet out = set;
  if (set.spectra.empty()) return out;
  const size_t per = set.spectra.size() / set.size();
  for (size_t r = 0; r < names.size(); ++r) {
    const std::vector<size_t>& mine = rows[names[r]];
    const std::vector<size_t>& other = rows[names[(r + 1) % names.size()]];
    for (size_t j = 0; j < mine.size(); ++j) {
      const auto from = set.spectra.begin() + static_cast<std::ptrdiff_t>(other[j % other.size()] * per);
      std::copy(from, from + static_cast<std::ptrdiff_t>(per), out.spectra.begin() + static_cast<std::ptrdiff_t>(mine[j] * per));
    }
  }
  return out;
}

std::vector<int> ChannelsForCount(int count) {
  switch (count) {
    case 1: return {0};
    case 2: return {0, 3};
    case 4: return {0, 1, 3, 4};
    case 6: return {0, 1, 2, 3, 4, 5};
    default: return {};
  }
}

PairSet LoadTrainingPairs(const PairSetOptions& options) {
  if (std::string error; !options.IsValid(&error)) throw std::invalid_argument(error);
  std::string train, test;
  Locate(options.dataset, &train, &test);
  const std::vector<RecordingInput> recordings = FindRecordings(train);
  PairSet set;
  set.input = options.input;
  for (size_t r = 0; r < recordings.size(); ++r) {
    const RecordingInput& rec = recordings[r];
    const std::vector<Frame> frames = ListFrames(rec.frames_dir);
    const std::vector<double> times = FrameTimes(frames, options.times, rec.frames_dir);
    const std::optional<NoiseSpec> noise = RecordingNoise(rec, r, options.input);
    std::vector<int> label(frames.size(), -1);  // -1: not a training pair
    if (options.all_frames) {
      std::fill(label.begin(), label.end(), 2);  // every frame, no label
    } else if (options.oracle) {
      if (rec.labels_path.empty()) {
        throw InputError((fs::path(rec.frames_dir).parent_path() / "labels.txt").string(), "",
                         "missing: --oracle labels the pairs from labels.txt");
      }
      const std::vector<bool> has = ReadLabels(rec.labels_path, frames.size(), rec.labels_base);
      for (size_t i = 0; i < frames.size(); ++i) label[i] = has[i] ? 1 : 0;
    } else {
      RecordingInput unlabelled = rec;
      unlabelled.labels_path.clear();
      const RecordingHeuristic h = RunHeuristic(unlabelled, options.times, options.volume, options.heuristic,
                                                noise ? &*noise : nullptr);
      for (size_t i = 0; i < frames.size(); ++i) {
        const HeuristicLabel l = h.classification.labels[i];
        label[i] = l == HeuristicLabel::kPositive ? 1 : l == HeuristicLabel::kNegative ? 0 : -1;
      }
    }
    const std::map<std::string, std::string> held_out = TestStems(test, rec.name);
    std::vector<size_t> selected;
    for (size_t i = 0; i < frames.size(); ++i) {
      if (label[i] >= 0 && !held_out.count(frames[i].stem)) selected.push_back(i);
    }
    CheckRoom(set, selected.size(), options.with_images, options.with_spectra, options.dataset);
    for (const size_t i : selected) {
      set.keys.push_back(rec.name + "/" + frames[i].stem);
      if (!options.all_frames) set.labels.push_back(label[i]);
      AppendImage(frames[i].path, options.input, options.with_images ? &set.images : nullptr, &set);
    }
    if (options.with_spectra) AppendSpectra(rec, noise, frames, times, selected, options.input, &set.spectra);
    set.recordings.push_back(rec.name);
  }
  const int pos = set.positives();
  if (options.all_frames) {
    if (set.size() == 0) throw InputError(options.dataset, "", "holds no training frame");
  } else if (pos == 0 || pos == static_cast<int>(set.size())) {
    throw InputError(options.dataset, "", std::string("has no ") + (pos == 0 ? "Positive" : "Negative") +
                                              " training pair (" + std::to_string(set.size()) +
                                              " pair(s)): the loss needs both");
  }
  return set;
}

PairSet LoadTestInputs(const std::string& dataset, const InputOptions& input, const FrameTimeOptions& times,
                       const std::vector<std::string>& only) {
  if (std::string error; !input.IsValid(&error) || !times.IsValid(&error)) throw std::invalid_argument(error);
  std::string train, test;
  Locate(dataset, &train, &test);
  if (test.empty()) throw InputError(dataset, "", "expected a dataset root with train/ and test/");
  const std::set<std::string> wanted(only.begin(), only.end());
  const std::vector<RecordingInput> recordings = FindRecordings(train);
  PairSet set;
  set.input = input;
  for (size_t r = 0; r < recordings.size(); ++r) {
    const RecordingInput& rec = recordings[r];
    const std::map<std::string, std::string> stems = TestStems(test, rec.name);
    if (stems.empty()) continue;
    const std::vector<Frame> frames = ListFrames(rec.frames_dir);
    const std::vector<double> t = FrameTimes(frames, times, rec.frames_dir);
    std::map<std::string, size_t> by_stem;
    for (size_t i = 0; i < frames.size(); ++i) by_stem[frames[i].stem] = i;
    std::vector<size_t> selected;
    for (const auto& entry : stems) {
      const std::string& stem = entry.first;
      const std::string key = rec.name + "/" + stem;
      if (!wanted.empty() && !wanted.count(key)) continue;
      const auto it = by_stem.find(stem);
      if (it == by_stem.end()) {
        throw InputError((fs::path(test) / rec.name / stem).string(), "",
                         "a test image without its frame in " + rec.frames_dir + " (whose audio it needs)");
      }
      selected.push_back(it->second);
    }
    std::sort(selected.begin(), selected.end());
    CheckRoom(set, selected.size(), true, true, dataset);
    for (const size_t i : selected) {
      // The test image itself (its pixels are the ones the boxes are drawn on).
      set.keys.push_back(rec.name + "/" + frames[i].stem);
      AppendImage(stems.at(frames[i].stem), input, &set.images, &set);
    }
    AppendSpectra(rec, RecordingNoise(rec, r, input), frames, t, selected, input, &set.spectra);
    set.recordings.push_back(rec.name);
  }
  if (!wanted.empty() && set.size() != wanted.size()) {
    for (const std::string& k : wanted) {
      if (std::find(set.keys.begin(), set.keys.end(), k) == set.keys.end()) {
        throw std::invalid_argument("no test image has the key \"" + k + "\"");
      }
    }
  }
  if (set.size() == 0) throw InputError(test, "", "holds no test image of a recording in " + train);
  return set;
}

}  // namespace avdet::models
