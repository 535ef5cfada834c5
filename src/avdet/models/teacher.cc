#include "avdet/models/teacher.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "avdet/core/error.h"
#include "avdet/core/output_error.h"
#include "avdet/core/random.h"
#include "avdet/io/atomic_file.h"
#include "avdet/models/teacher_net.h"

namespace avdet::models {

namespace {

constexpr const char* kKindKey = "avdet.kind";
constexpr const char* kInputKey = "avdet.input";
constexpr const char* kMetadataKey = "avdet.metadata";

// Runs `fn` with libtorch on `threads` intra-op threads, then restores the count.
class TorchThreads {
 public:
  explicit TorchThreads(int threads) : before_(torch::get_num_threads()) { torch::set_num_threads(threads); }
  ~TorchThreads() { torch::set_num_threads(before_); }

 private:
  int before_;
};

nlohmann::json InputJson(const InputOptions& in, int embedding) {
  nlohmann::json j;
  j["channels"] = in.channels;
  j["image_width"] = in.image_width;
  j["image_height"] = in.image_height;
  j["spec_bins"] = in.spec_bins;
  j["spec_frames"] = in.spec_frames;
  j["snr_db"] = in.snr_db ? nlohmann::json(*in.snr_db) : nlohmann::json(nullptr);
  j["noise_seed"] = in.noise_seed;
  j["embedding"] = embedding;
  return j;
}

// The tensor N x ... of rows [from, to) of a planar float block of `per` floats each.
torch::Tensor Rows(const std::vector<float>& data, size_t per, const std::vector<size_t>& rows,
                   std::vector<int64_t> shape) {
  torch::Tensor t = torch::empty(shape, torch::kFloat32);
  float* out = t.data_ptr<float>();
  for (size_t i = 0; i < rows.size(); ++i) std::copy_n(data.data() + rows[i] * per, per, out + i * per);
  return t;
}

}  // namespace

TeacherNetImpl::TeacherNetImpl(int audio_channels, int embedding) {
  namespace nn = torch::nn;
  image1 = register_module("image1", nn::Conv2d(nn::Conv2dOptions(3, 32, 3).stride(2).padding(1)));
  image2 = register_module("image2", nn::Conv2d(nn::Conv2dOptions(32, 64, 3).stride(2).padding(1)));
  image3 = register_module("image3", nn::Conv2d(nn::Conv2dOptions(64, embedding, 3).stride(2).padding(1)));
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
  return true;
}

int ResolveThreads(int threads) {
  if (threads > 0) return std::min(threads, 64);
  return std::clamp(static_cast<int>(std::thread::hardware_concurrency()), 1, 64);
}

struct Teacher::Impl {
  InputOptions input;
  int embedding = 64;
  TeacherNet net{nullptr};
  std::string metadata = "{}";
};

Teacher::Teacher(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Teacher::~Teacher() = default;
Teacher::Teacher(Teacher&&) noexcept = default;
Teacher& Teacher::operator=(Teacher&&) noexcept = default;

Teacher::Teacher(const InputOptions& input, int embedding, uint64_t seed) : impl_(std::make_unique<Impl>()) {
  if (std::string error; !input.IsValid(&error)) throw std::invalid_argument(error);
  if (embedding < 1 || embedding > 1024) throw std::invalid_argument("embedding: expected 1 to 1024");
  impl_->input = input;
  impl_->embedding = embedding;
  torch::manual_seed(seed);
  impl_->net = TeacherNet(static_cast<int>(input.channels.size()), embedding);
}

const InputOptions& Teacher::input() const { return impl_->input; }
int Teacher::embedding() const { return impl_->embedding; }
const std::string& Teacher::metadata() const { return impl_->metadata; }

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
  torch::manual_seed(options.seed);
  TeacherNet& net = impl_->net;
  net->train();
  torch::optim::Adam optimizer(net->parameters(), torch::optim::AdamOptions(options.learning_rate));
  UniformRandom order_random(DeriveSeed(options.seed, 1));
  std::vector<size_t> order(pairs.size());
  std::iota(order.begin(), order.end(), size_t{0});
  const int64_t k = static_cast<int64_t>(in.channels.size());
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
      if (options.cross_negatives && !positive.empty() && !negative.empty()) {
        // Positive audio over a Negative image: a Negative pair.
        std::vector<int64_t> image_of(positive.size());
        for (size_t i = 0; i < positive.size(); ++i) {
          image_of[i] = negative[static_cast<size_t>(order_random.Int(0, static_cast<int>(negative.size()) - 1))];
        }
        batch_images = torch::cat({images, images.index_select(0, torch::tensor(image_of))});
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
    if (progress) progress({epoch, options.epochs, last, s > 0 ? static_cast<double>(seen) / s : 0.0});
  }
  net->eval();
  return last;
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
  const int64_t k = static_cast<int64_t>(in.channels.size());
  constexpr size_t kBatch = 64;
  for (size_t from = 0; from < inputs.size(); from += kBatch) {
    std::vector<size_t> rows;
    for (size_t i = from; i < std::min(inputs.size(), from + kBatch); ++i) rows.push_back(i);
    const int64_t n = static_cast<int64_t>(rows.size());
    const torch::Tensor images = Rows(inputs.images, inputs.image_floats(), rows, {n, 3, in.image_height, in.image_width});
    const torch::Tensor spectra = Rows(inputs.spectra, inputs.spec_floats(), rows, {n, k, in.spec_bins, in.spec_frames});
    const torch::Tensor p = torch::sigmoid(impl_->net->Logits(images, spectra)).contiguous();
    const int h = static_cast<int>(p.size(1)), w = static_cast<int>(p.size(2));
    for (int64_t i = 0; i < n; ++i) {
      cv::Mat m(h, w, CV_32F);
      std::copy_n(p[i].data_ptr<float>(), static_cast<size_t>(h) * w, m.ptr<float>());
      out.push_back(m);
    }
  }
  return out;
}

void Teacher::Save(const std::string& path, const std::string& metadata) const {
  torch::serialize::OutputArchive archive;
  for (const auto& p : impl_->net->named_parameters()) archive.write(p.key(), p.value());
  for (const auto& b : impl_->net->named_buffers()) archive.write(b.key(), b.value(), /*is_buffer=*/true);
  archive.write(kKindKey, c10::IValue(std::string("teacher")));
  archive.write(kInputKey, c10::IValue(InputJson(impl_->input, impl_->embedding).dump()));
  archive.write(kMetadataKey, c10::IValue(metadata));
  std::ostringstream bytes;
  archive.save_to(bytes);
  WriteFileAtomically(path, bytes.str());
  impl_->metadata = metadata;
}

Teacher Teacher::Load(const std::string& path) {
  const std::string kNotOne = "not an avdet teacher model (write one with `avdet train teacher`)";
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path, "", "cannot open: no such model file");
  torch::serialize::InputArchive archive;
  c10::IValue kind, input, metadata;
  try {
    archive.load_from(path);
    if (!archive.try_read(kKindKey, kind) || !kind.isString() || kind.toStringRef() != "teacher") {
      throw InputError(path, "", kNotOne);
    }
    if (!archive.try_read(kInputKey, input) || !input.isString() || !archive.try_read(kMetadataKey, metadata) ||
        !metadata.isString()) {
      throw InputError(path, "", kNotOne + ": its options are missing");
    }
  } catch (const c10::Error&) {
    throw InputError(path, "", kNotOne);
  }
  InputOptions in;
  int embedding = 0;
  try {
    const nlohmann::json j = nlohmann::json::parse(input.toStringRef());
    in.channels = j.at("channels").get<std::vector<int>>();
    in.image_width = j.at("image_width").get<int>();
    in.image_height = j.at("image_height").get<int>();
    in.spec_bins = j.at("spec_bins").get<int>();
    in.spec_frames = j.at("spec_frames").get<int>();
    if (!j.at("snr_db").is_null()) in.snr_db = j.at("snr_db").get<double>();
    in.noise_seed = j.at("noise_seed").get<uint64_t>();
    embedding = j.at("embedding").get<int>();
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, kInputKey, std::string("malformed options: ") + e.what());
  }
  if (std::string error; !in.IsValid(&error) || embedding < 1 || embedding > 1024) {
    throw InputError(path, kInputKey, "options out of range: " + (error.empty() ? "embedding" : error));
  }
  Teacher t(in, embedding, 0);
  try {
    torch::NoGradGuard no_grad;
    auto restore = [&](const std::string& key, torch::Tensor value) {
      torch::Tensor stored;
      if (!archive.try_read(key, stored) || !stored.sizes().equals(value.sizes()) ||
          stored.scalar_type() != value.scalar_type()) {
        throw InputError(path, key, "missing or of the wrong shape");
      }
      value.copy_(stored);
    };
    for (auto& p : t.impl_->net->named_parameters()) restore(p.key(), p.value());
    for (auto& b : t.impl_->net->named_buffers()) restore(b.key(), b.value());
  } catch (const c10::Error&) {
    throw InputError(path, "", kNotOne + ": its weights cannot be read");
  }
  t.impl_->metadata = metadata.toStringRef();
  t.impl_->net->eval();
  return t;
}

}  // namespace avdet::models
