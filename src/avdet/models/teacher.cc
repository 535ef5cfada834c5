#include "avdet/models/teacher.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <numeric>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "avdet/core/dataset.h"
#include "avdet/core/error.h"
#include "avdet/core/output_error.h"
#include "avdet/core/random.h"
#include "avdet/models/teacher_net.h"
#include "avdet/models/torch_util.h"

namespace avdet::models {

TeacherNetImpl::TeacherNetImpl(int audio_channels, int embedding, bool replicate_padding) {
  namespace nn = torch::nn;
  const auto image_conv = [&](int in, int out) {
    nn::Conv2dOptions o = nn::Conv2dOptions(in, out, 3).stride(2).padding(1);
    if (replicate_padding) o.padding_mode(torch::kReplicate);
    return nn::Conv2d(o);
  };
  image1 = register_module("image1", image_conv(3, 32));
  image2 = register_module("image2", image_conv(32, 64));
  image3 = register_module("image3", image_conv(64, embedding));
  audio1 = register_module("audio1", nn::Conv2d(nn::Conv2dOptions(audio_channels, 32, 3).stride(2).padding(1)));
  audio2 = register_module("audio2", nn::Conv2d(nn::Conv2dOptions(32, 64, 3).stride(2).padding(1)));
  audio_out = register_module("audio_out", nn::Linear(64, embedding));

  bias = register_parameter("bias", torch::full({1}, 2.0));
  log_scale = register_parameter("log_scale", torch::zeros({1}));
}

torch::Tensor TeacherNetImpl::ImageFeatures(const torch::Tensor& images) {
  return image3(torch::relu(image2(torch::relu(image1(images)))));
}

torch::Tensor TeacherNetImpl::AudioFeatures(const torch::Tensor& spectra) {
  return audio_out(torch::relu(audio2(torch::relu(audio1(spectra)))).mean({2, 3}));
}

torch::Tensor TeacherNetImpl::Distances(const torch::Tensor& images, const torch::Tensor& spectra) {
  // Unit vectors (as AVE-Net's embeddings): D lies in [0, 4].
  const torch::Tensor f = torch::nn::functional::normalize(ImageFeatures(images),
                                                           torch::nn::functional::NormalizeFuncOptions().dim(1));
  const torch::Tensor a = torch::nn::functional::normalize(AudioFeatures(spectra),
                                                           torch::nn::functional::NormalizeFuncOptions().dim(1));
  return (f - a.unsqueeze(2).unsqueeze(3)).pow(2).sum(1);
}

torch::Tensor TeacherNetImpl::LogitsFromDistances(const torch::Tensor& distances) {
  return bias - torch::exp(log_scale) * distances;
}

torch::Tensor TeacherNetImpl::Logits(const torch::Tensor& images, const torch::Tensor& spectra) {
  return LogitsFromDistances(Distances(images, spectra));
}

torch::Tensor TeacherLoss(const torch::Tensor& logits, const torch::Tensor& labels) {
  const torch::Tensor top = std::get<0>(logits.flatten(1).max(1));
  return torch::binary_cross_entropy_with_logits(top, labels.to(torch::kFloat32));
}

bool TrainOptions::IsValid(std::string* error) const {
  if (epochs < 1 || epochs > 10000) return Invalid(error, "epochs: expected 1 to 10000");
  if (batch_size < 1 || batch_size > 4096) return Invalid(error, "batch size: expected 1 to 4096");
  if (!(learning_rate > 0 && learning_rate <= 1)) return Invalid(error, "learning rate: expected a number in (0, 1]");
  if (threads < 0 || threads > 64) return Invalid(error, "threads: expected 0 to 64");
  if (shift < 0 || shift > 64) return Invalid(error, "shift: expected 0 to 64 pixels");
  if (unshifted_epochs < 0 || unshifted_epochs > 10000) return Invalid(error, "unshifted epochs: expected 0 to 10000");
  if (restarts < 0 || restarts > 10) return Invalid(error, "restarts: expected 0 to 10");
  if (!(plateau_ratio > 0 && plateau_ratio <= 1)) return Invalid(error, "plateau ratio: expected a number in (0, 1]");
  return true;
}

int ResolveThreads(int threads) {
  if (threads > 0) return std::min(threads, 64);
  return std::clamp(static_cast<int>(std::thread::hardware_concurrency()), 1, 64);
}

void UseThreads(int threads) { torch::set_num_threads(ResolveThreads(threads)); }

namespace {

// `visit(images, spectra)` for the pairs of `set` in order, 64 at a time.
template <class Visit>
void ForEachInputBatch(const PairSet& set, Visit&& visit) {
  const InputOptions& in = set.input;
  const int64_t k = static_cast<int64_t>(in.channels.size());
  constexpr size_t kBatch = 64;
  for (size_t from = 0; from < set.size(); from += kBatch) {
    std::vector<size_t> rows;
    for (size_t i = from; i < std::min(set.size(), from + kBatch); ++i) rows.push_back(i);
    const int64_t n = static_cast<int64_t>(rows.size());
    visit(Rows(set.images, set.image_floats(), rows, {n, 3, in.image_height, in.image_width}),
          Rows(set.spectra, set.spec_floats(), rows, {n, k, in.spec_bins, in.spec_frames}));
  }
}

// Each image of N x 3 x H x W moved by (dx, dy) whole pixels, |dx|, |dy| <=
// `most`, its edge rows and columns repeated into what it uncovers.
torch::Tensor ShiftImages(const torch::Tensor& images, int most, UniformRandom* random) {
  namespace F = torch::nn::functional;
  const int64_t h = images.size(2), w = images.size(3);
  const torch::Tensor padded = F::pad(images, F::PadFuncOptions({most, most, most, most}).mode(torch::kReplicate));
  std::vector<torch::Tensor> out;
  for (int64_t i = 0; i < images.size(0); ++i) {
    const int64_t dx = random->Int(-most, most), dy = random->Int(-most, most);
    out.push_back(padded[i].narrow(1, most - dy, h).narrow(2, most - dx, w));
  }
  return torch::stack(out);
}

}  // namespace

double CalibrationShift(const std::vector<double>& max_logits, const std::vector<int>& labels) {
  if (max_logits.size() != labels.size()) throw std::invalid_argument("CalibrationShift: one label per logit");
  std::vector<std::pair<double, int>> z;
  double positives = 0, negatives = 0;
  for (size_t i = 0; i < max_logits.size(); ++i) {
    if (!std::isfinite(max_logits[i])) throw std::invalid_argument("CalibrationShift: logits must be finite");
    z.emplace_back(max_logits[i], labels[i] == 1);
    (labels[i] == 1 ? positives : negatives) += 1;
  }
  if (positives == 0 || negatives == 0) return 0;
  std::sort(z.begin(), z.end());
  // Cut j lies between z[j - 1] and z[j]: the pairs below it are called
  // Negative. Only cuts between distinct values are thresholds.
  const size_t n = z.size();
  double best = 0, negatives_below = 0, positives_below = 0;
  std::optional<size_t> first, last;
  bool in_run = false;
  for (size_t j = 0; j <= n; ++j) {
    if (j > 0) (z[j - 1].second ? positives_below : negatives_below) += 1;
    if (j > 0 && j < n && z[j - 1].first == z[j].first) continue;
    const double youden = negatives_below / negatives + (positives - positives_below) / positives - 1;
    if (youden > best + 1e-12) {
      best = youden;
      first = last = j;
      in_run = true;
    } else if (in_run && youden >= best - 1e-12) {
      last = j;
    } else {
      in_run = false;
    }
  }
  if (!first) return 0;
  const double low = *first == 0 ? z.front().first - 1 : z[*first - 1].first;
  const double high = *last == n ? z.back().first + 1 : z[*last].first;
  return (low + high) / 2;
}

double AudioOnlyLoss(size_t positives, size_t negatives) {
  if (positives == 0 || negatives == 0) return 0;
  const double p = static_cast<double>(positives), n = static_cast<double>(negatives);
  return 2 * p * std::log(2.0) / (2 * p + n);
}

struct Teacher::Impl {
  InputOptions input;
  int embedding = 64;
  bool replicate_padding = true;  // the image encoder's padding (teacher_net.h)
  TeacherNet net{nullptr};
  std::string metadata = "{}";
  std::string source;  // the model file it was loaded from ("" when trained here)
  double calibration_shift = 0;
  std::vector<double> attempt_losses;
  double audio_only_loss = 0;
};

Teacher::Teacher(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Teacher::~Teacher() = default;
Teacher::Teacher(Teacher&&) noexcept = default;
Teacher& Teacher::operator=(Teacher&&) noexcept = default;

Teacher::Teacher(const InputOptions& input, int embedding, uint64_t seed) : Teacher(input, embedding, seed, true) {}

Teacher::Teacher(const InputOptions& input, int embedding, uint64_t seed, bool replicate_padding)
    : impl_(std::make_unique<Impl>()) {
  if (std::string error; !input.IsValid(&error)) throw std::invalid_argument(error);
  if (embedding < 1 || embedding > 1024) throw std::invalid_argument("embedding: expected 1 to 1024");
  if (input.audio_features != AudioFeatures::kSpectrogram) throw std::invalid_argument(kTeacherReadsSpectrograms);
  impl_->input = input;
  impl_->embedding = embedding;
  impl_->replicate_padding = replicate_padding;
  impl_->net = Seeded(seed, [&] { return TeacherNet(static_cast<int>(input.channels.size()), embedding, replicate_padding); });
}

const InputOptions& Teacher::input() const { return impl_->input; }
int Teacher::embedding() const { return impl_->embedding; }
const std::string& Teacher::metadata() const { return impl_->metadata; }
double Teacher::calibration_shift() const { return impl_->calibration_shift; }
int Teacher::restarts() const {
  return impl_->attempt_losses.empty() ? 0 : static_cast<int>(impl_->attempt_losses.size()) - 1;
}
const std::vector<double>& Teacher::attempt_losses() const { return impl_->attempt_losses; }
double Teacher::audio_only_loss() const { return impl_->audio_only_loss; }

double Teacher::TrainAttempt(const PairSet& pairs, const TrainOptions& options, int attempt,
                             const std::function<void(const EpochProgress&)>& progress) {
  const InputOptions& in = impl_->input;
  TeacherNet& net = impl_->net;
  net->train();
  torch::optim::Adam optimizer(net->parameters(), torch::optim::AdamOptions(options.learning_rate));
  UniformRandom order_random(attempt == 0 ? DeriveSeed(options.seed, 1) : DeriveSeed(DeriveSeed(options.seed, 1), 3000 + static_cast<uint64_t>(attempt)));
  std::vector<size_t> order(pairs.size());
  std::iota(order.begin(), order.end(), size_t{0});
  const int64_t k = static_cast<int64_t>(in.channels.size());
  // The Negative pairs of each recording (the key's part before its last
  // '/'), and of the whole set, for same-recording cross Negatives.
  std::map<std::string, std::vector<size_t>> negatives_of;
  std::vector<size_t> all_negatives;
  for (size_t i = 0; i < pairs.size(); ++i) {
    if (pairs.labels[i] == 1) continue;
    negatives_of[SceneOfKey(pairs.keys[i])].push_back(i);
    all_negatives.push_back(i);
  }
  double last = 0;
  for (int epoch = 1; epoch <= options.epochs; ++epoch) {
    const auto t0 = std::chrono::steady_clock::now();
    for (size_t i = order.size(); i > 1; --i) {  // Fisher-Yates
      std::swap(order[i - 1], order[static_cast<size_t>(order_random.Int(0, static_cast<int>(i - 1)))]);
    }
    double sum = 0;
    size_t seen = 0;
    for (size_t from = 0; from < order.size(); from += static_cast<size_t>(options.batch_size)) {
      const std::vector<size_t> rows(order.begin() + static_cast<std::ptrdiff_t>(from),
                                     order.begin() + static_cast<std::ptrdiff_t>(std::min(order.size(), from + static_cast<size_t>(options.batch_size))));
      const int64_t n = static_cast<int64_t>(rows.size());
      const torch::Tensor images = Rows(pairs.images, pairs.image_floats(), rows, {n, 3, in.image_height, in.image_width});
      const torch::Tensor spectra = Rows(pairs.spectra, pairs.spec_floats(), rows, {n, k, in.spec_bins, in.spec_frames});
      std::vector<float> label_values(rows.size());
      std::vector<int64_t> positive, negative;
      for (size_t i = 0; i < rows.size(); ++i) {
        label_values[i] = static_cast<float>(pairs.labels[rows[i]]);
        (pairs.labels[rows[i]] == 1 ? positive : negative).push_back(static_cast<int64_t>(i));
      }
      torch::Tensor batch_images = images, batch_spectra = spectra;
      if (options.shift > 0 && epoch > options.unshifted_epochs) batch_images = ShiftImages(images, options.shift, &order_random);
      if (options.cross_negatives && options.same_recording_negatives && !positive.empty() && !all_negatives.empty()) {
        // Positive audio over a Negative image of its own recording.
        std::vector<size_t> image_rows(positive.size());
        for (size_t i = 0; i < positive.size(); ++i) {
          const auto it = negatives_of.find(SceneOfKey(pairs.keys[rows[static_cast<size_t>(positive[i])]]));
          const std::vector<size_t>& from = it != negatives_of.end() ? it->second : all_negatives;
          image_rows[i] = from[static_cast<size_t>(order_random.Int(0, static_cast<int>(from.size()) - 1))];
        }
        torch::Tensor cross = Rows(pairs.images, pairs.image_floats(), image_rows,
                                   {static_cast<int64_t>(image_rows.size()), 3, in.image_height, in.image_width});
        if (options.shift > 0 && epoch > options.unshifted_epochs) cross = ShiftImages(cross, options.shift, &order_random);
        batch_images = torch::cat({batch_images, cross});
        batch_spectra = torch::cat({spectra, spectra.index_select(0, torch::tensor(positive))});
        label_values.resize(label_values.size() + positive.size(), 0.f);
      } else if (options.cross_negatives && !positive.empty() && !negative.empty()) {
        // Positive audio over a Negative image of the batch: a Negative pair.
        std::vector<int64_t> image_of(positive.size());
        for (size_t i = 0; i < positive.size(); ++i) {
          image_of[i] = negative[static_cast<size_t>(order_random.Int(0, static_cast<int>(negative.size()) - 1))];
        }
        batch_images = torch::cat({batch_images, batch_images.index_select(0, torch::tensor(image_of))});
        batch_spectra = torch::cat({spectra, spectra.index_select(0, torch::tensor(positive))});
        label_values.resize(label_values.size() + positive.size(), 0.f);
      }
      const torch::Tensor labels = torch::tensor(label_values);
      optimizer.zero_grad();
      const torch::Tensor loss = TeacherLoss(net->Logits(batch_images, batch_spectra), labels);
      loss.backward();
      optimizer.step();
      sum += loss.item<double>() * static_cast<double>(label_values.size());
      seen += label_values.size();
    }
    last = sum / static_cast<double>(seen);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (progress) progress({epoch, options.epochs, last, s > 0 ? static_cast<double>(seen) / s : 0.0, attempt});
  }
  return last;
}

double Teacher::Train(const PairSet& pairs, const TrainOptions& options,
                      const std::function<void(const EpochProgress&)>& progress) {
  if (std::string error; !options.IsValid(&error)) throw std::invalid_argument(error);
  const InputOptions& in = impl_->input;
  if (pairs.input.channels != in.channels || pairs.input.image_width != in.image_width ||
      pairs.input.image_height != in.image_height || pairs.input.spec_bins != in.spec_bins ||
      pairs.input.spec_frames != in.spec_frames) {
    throw std::invalid_argument("the pairs were built for other inputs than the teacher's");
  }
  if (pairs.size() == 0 || pairs.labels.size() != pairs.size()) {
    throw std::invalid_argument("training needs labelled pairs");
  }
  const TorchThreads threads(ResolveThreads(options.threads));
  const int64_t k = static_cast<int64_t>(in.channels.size());
  const size_t positives = static_cast<size_t>(pairs.positives());
  impl_->audio_only_loss = options.cross_negatives ? AudioOnlyLoss(positives, pairs.size() - positives) : 0;
  impl_->attempt_losses.clear();
  TeacherNet best{nullptr};
  double best_loss = 0;
  for (int attempt = 0; attempt <= options.restarts; ++attempt) {
    // Attempt 0 trains the weights the teacher holds; a restart draws new
    // ones and a new batch order from the seed.
    if (attempt > 0) {
      impl_->net = Seeded(DeriveSeed(options.seed, 1000 + static_cast<uint64_t>(attempt)),
                          [&] { return TeacherNet(static_cast<int>(k), impl_->embedding, impl_->replicate_padding); });
    }
    const double loss = TrainAttempt(pairs, options, attempt, progress);
    impl_->attempt_losses.push_back(loss);
    if (!best || loss < best_loss) {
      best = impl_->net;
      best_loss = loss;
    }
    if (impl_->audio_only_loss <= 0 || loss <= options.plateau_ratio * impl_->audio_only_loss) break;
  }
  impl_->net = best;
  TeacherNet& net = impl_->net;
  net->eval();
  impl_->calibration_shift = 0;
  if (options.calibrate) {
    // The training pairs' heatmap maxima (no cross Negatives), in batches.
    torch::NoGradGuard no_grad;
    std::vector<double> top;
    ForEachInputBatch(pairs, [&](const torch::Tensor& images, const torch::Tensor& spectra) {
      const torch::Tensor m = std::get<0>(net->Logits(images, spectra).flatten(1).max(1)).to(torch::kFloat64).contiguous();
      top.insert(top.end(), m.data_ptr<double>(), m.data_ptr<double>() + m.numel());
    });
    impl_->calibration_shift = CalibrationShift(top, pairs.labels);
    net->bias.data().sub_(impl_->calibration_shift);
  }
  return best_loss;
}

std::vector<cv::Mat> Teacher::Heatmaps(const PairSet& inputs, int threads) const {
  const InputOptions& in = impl_->input;
  if (inputs.input.channels != in.channels || inputs.input.image_width != in.image_width ||
      inputs.input.image_height != in.image_height || inputs.input.spec_bins != in.spec_bins ||
      inputs.input.spec_frames != in.spec_frames) {
    throw std::invalid_argument("the inputs were built for other inputs than the teacher's");
  }
  const TorchThreads scope(ResolveThreads(threads));
  torch::NoGradGuard no_grad;
  impl_->net->eval();
  std::vector<cv::Mat> out;
  ForEachInputBatch(inputs, [&](const torch::Tensor& images, const torch::Tensor& spectra) {
    const int64_t n = images.size(0);
    const torch::Tensor p = torch::sigmoid(impl_->net->Logits(images, spectra)).contiguous();
    if (!torch::isfinite(p).all().item<bool>()) {
      throw InputError(impl_->source.empty() ? "the teacher" : impl_->source, "",
                       "gives heatmap values that are not finite numbers (corrupted weights?)");
    }
    const int h = static_cast<int>(p.size(1)), w = static_cast<int>(p.size(2));
    for (int64_t i = 0; i < n; ++i) {
      cv::Mat m(h, w, CV_32F);
      std::copy_n(p[i].data_ptr<float>(), static_cast<size_t>(h) * w, m.ptr<float>());
      out.push_back(m);
    }
  });
  return out;
}

void Teacher::Save(const std::string& path, const std::string& metadata) const {
  SaveModel(path, *impl_->net, "teacher",
            InputJson(impl_->input, {{"embedding", impl_->embedding}, {"image_padding", impl_->replicate_padding ? 1 : 0}}),
            metadata);
  impl_->metadata = metadata;
}

Teacher Teacher::Load(const std::string& path) {
  ModelFile file = OpenModel(path, "teacher");
  // "image_padding" (1 replicate, 0 zeros) is absent from files written
  // before the padding was chosen: they were trained with zeros.
  std::map<std::string, int> extra = {{"embedding", 0}, {"image_padding", 0}};
  const InputOptions in = ParseInputJson(file.input_json, path, &extra, {"image_padding"});
  const int embedding = extra["embedding"];
  if (embedding < 1 || embedding > 1024) throw InputError(path, "avdet.input", "embedding out of range");
  if (extra["image_padding"] != 0 && extra["image_padding"] != 1) {
    throw InputError(path, "avdet.input", "image_padding: expected 0 (zeros) or 1 (replicate)");
  }
  if (in.audio_features != AudioFeatures::kSpectrogram) throw InputError(path, "avdet.input", kTeacherReadsSpectrograms);
  Teacher t(in, embedding, 0, extra["image_padding"] == 1);
  RestoreModel(file, *t.impl_->net, path);
  t.impl_->metadata = file.metadata;
  t.impl_->source = path;
  t.impl_->net->eval();
  return t;
}

}  // namespace avdet::models
