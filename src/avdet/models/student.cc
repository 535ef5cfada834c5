#include "avdet/models/student.h"

#include <opencv2/dnn.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "avdet/core/error.h"
#include "avdet/core/random.h"
#include "avdet/metrics/iou.h"
#include "avdet/models/student_net.h"
#include "avdet/models/torch_util.h"

namespace avdet::models {

StudentNetImpl::StudentNetImpl(int in_channels, int rows, int cols, bool spatial_head)
    : grid_rows(rows), grid_cols(cols), spatial(spatial_head) {
  namespace nn = torch::nn;
  conv1 = register_module("conv1", nn::Conv2d(nn::Conv2dOptions(in_channels, 32, 3).stride(2).padding(1)));
  conv2 = register_module("conv2", nn::Conv2d(nn::Conv2dOptions(32, 64, 3).stride(2).padding(1)));
  conv3 = register_module("conv3", nn::Conv2d(nn::Conv2dOptions(64, 128, 3).stride(2).padding(1)));
  if (spatial) {
    pool = register_module("pool", nn::AdaptiveAvgPool2d(nn::AdaptiveAvgPool2dOptions({rows, cols})));
    cell_hidden = register_module("cell_hidden", nn::Conv2d(nn::Conv2dOptions(128, 64, 1)));
    cell_out = register_module("cell_out", nn::Conv2d(nn::Conv2dOptions(64, 5, 1)));
  } else {
    pool = register_module("pool", nn::AdaptiveAvgPool2d(nn::AdaptiveAvgPool2dOptions({4, 8})));
    hidden = register_module("hidden", nn::Linear(128 * 4 * 8, 256));
    out = register_module("out", nn::Linear(256, rows * cols * 5));
  }
}

torch::Tensor StudentNetImpl::forward(const torch::Tensor& inputs) {
  torch::Tensor x = torch::relu(conv3(torch::relu(conv2(torch::relu(conv1(inputs))))));
  if (spatial) {
    x = cell_out(torch::relu(cell_hidden(pool(x))));  // N x 5 x G_h x G_w
    return x.permute({0, 2, 3, 1}).contiguous();
  }
  x = pool(x).flatten(1);
  x = out(torch::relu(hidden(x)));
  return x.view({inputs.size(0), grid_rows, grid_cols, 5});
}

torch::Tensor StudentNetImpl::ObjectnessBias() {
  using torch::indexing::Slice;
  if (spatial) return cell_out->bias.index({Slice(0, 1)});
  return out->bias.view({grid_rows * grid_cols, 5}).index({Slice(), 0});
}

double F1Threshold(const std::vector<double>& logits, const std::vector<int>& labels, double positives) {
  if (logits.size() != labels.size()) throw std::invalid_argument("F1Threshold: one label per logit");
  std::vector<std::pair<double, int>> z;
  double labelled = 0;
  for (size_t i = 0; i < logits.size(); ++i) {
    if (!std::isfinite(logits[i])) throw std::invalid_argument("F1Threshold: logits must be finite");
    z.emplace_back(logits[i], labels[i] == 1 ? 1 : 0);
    labelled += labels[i] == 1;
  }
  if (positives < 0) positives = labelled;
  if (positives <= 0 || z.empty()) return 0;
  std::sort(z.begin(), z.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  // Cut j calls the j highest logits positive; only cuts between distinct
  // values are thresholds.
  double best = -1, tp = 0;
  size_t best_cut = 0;
  for (size_t j = 1; j <= z.size(); ++j) {
    tp += z[j - 1].second;
    if (j < z.size() && z[j - 1].first == z[j].first) continue;
    const double f1 = 2 * tp / (static_cast<double>(j) + positives);
    if (f1 > best + 1e-12) {
      best = f1;
      best_cut = j;
    }
  }
  if (best <= 0) return 0;
  const double high = z[best_cut - 1].first;
  const double low = best_cut == z.size() ? high - 1 : z[best_cut].first;
  return (low + high) / 2;
}

torch::Tensor FocalLoss(const torch::Tensor& logits, const torch::Tensor& targets, double gamma, double alpha) {
  const torch::Tensor p = torch::sigmoid(logits);
  const torch::Tensor ce = torch::binary_cross_entropy_with_logits(
      logits, targets, {}, {}, torch::Reduction::None);
  const torch::Tensor p_t = p * targets + (1 - p) * (1 - targets);
  const torch::Tensor alpha_t = alpha * targets + (1 - alpha) * (1 - targets);
  return (alpha_t * (1 - p_t).pow(gamma) * ce).sum();
}

torch::Tensor StudentLoss(const torch::Tensor& output, const torch::Tensor& objectness, const torch::Tensor& boxes) {
  using torch::indexing::Slice;
  const torch::Tensor logits = output.index({"...", 0});
  const torch::Tensor positives = objectness.sum().clamp_min(1.0);
  torch::Tensor loss = FocalLoss(logits, objectness) / positives;
  const torch::Tensor mask = objectness > 0.5;
  if (mask.any().item<bool>()) {
    const torch::Tensor predicted = torch::sigmoid(output.index({"...", Slice(1, 5)})).index({mask});
    loss = loss + torch::l1_loss(predicted, boxes.index({mask}));
  }
  return loss;
}

bool StudentOptions::IsValid(std::string* error) const {
  if (grid_rows < 1 || grid_rows > 64 || grid_cols < 1 || grid_cols > 64) {
    return Invalid(error, "the student's grid: expected 1 to 64 cells per side");
  }
  if (head != StudentHead::kAuto && head != StudentHead::kFlat && head != StudentHead::kSpatial) {
    return Invalid(error, "the student's head: expected auto, flat or spatial");
  }
  return true;
}

bool StudentPredictOptions::IsValid(std::string* error) const {
  if (!(min_score >= 0 && min_score <= 1)) return Invalid(error, "min score: expected a number in [0, 1]");
  if (!(nms_iou > 0 && nms_iou <= 1)) return Invalid(error, "NMS IoU: expected a number in (0, 1]");
  if (max_boxes < 1 || max_boxes > 10000) return Invalid(error, "max boxes: expected 1 to 10000");
  return true;
}

struct Student::Impl {
  InputOptions input;
  StudentOptions options;
  StudentNet net{nullptr};
  std::string metadata = "{}";
  std::string source;  // the model file it was loaded from ("" when trained here)
  double calibration_shift = 0;

  int in_channels() const {
    return options.input == StudentInput::kImage ? 3 : static_cast<int>(input.audio_channels());
  }
  // The network's inputs for `rows` of `set`.
  torch::Tensor Inputs(const PairSet& set, const std::vector<size_t>& rows) const {
    const int64_t n = static_cast<int64_t>(rows.size());
    if (options.input == StudentInput::kImage) {
      return Rows(set.images, set.image_floats(), rows, {n, 3, input.image_height, input.image_width});
    }
    return Rows(set.spectra, set.spec_floats(), rows,
                {n, static_cast<int64_t>(input.audio_channels()), input.spec_bins, input.spec_frames});
  }
  void CheckSet(const PairSet& set) const {
    const bool image = options.input == StudentInput::kImage;
    if (set.input.channels != input.channels || set.input.image_width != input.image_width ||
        set.input.image_height != input.image_height || set.input.spec_bins != input.spec_bins ||
        set.input.spec_frames != input.spec_frames || set.input.audio_features != input.audio_features ||
        set.input.gcc_max_delay_ms != input.gcc_max_delay_ms) {
      throw std::invalid_argument("the frames were built for other inputs than the student's");
    }
    if ((image ? set.images.size() : set.spectra.size()) != set.size() * (image ? set.image_floats() : set.spec_floats())) {
      throw std::invalid_argument(std::string("the frames lack the student's input (") + (image ? "images" : "spectra") + ")");
    }
    if (set.widths.size() != set.size() || set.heights.size() != set.size()) {
      throw std::invalid_argument("the frames lack their image sizes");
    }
  }
};

Student::Student(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Student::~Student() = default;
Student::Student(Student&&) noexcept = default;
Student& Student::operator=(Student&&) noexcept = default;

Student::Student(const InputOptions& input, const StudentOptions& options, uint64_t seed)
    : impl_(std::make_unique<Impl>()) {
  if (std::string error; !input.IsValid(&error) || !options.IsValid(&error)) throw std::invalid_argument(error);
  impl_->input = input;
  impl_->options = options;
  if (options.head == StudentHead::kAuto) {
    impl_->options.head = options.input == StudentInput::kImage ? StudentHead::kSpatial : StudentHead::kFlat;
  }
  impl_->net = Seeded(seed, [&] {
    return StudentNet(impl_->in_channels(), options.grid_rows, options.grid_cols,
                      impl_->options.head == StudentHead::kSpatial);
  });
}

double Student::calibration_shift() const { return impl_->calibration_shift; }

const InputOptions& Student::input() const { return impl_->input; }
const StudentOptions& Student::options() const { return impl_->options; }
const std::string& Student::metadata() const { return impl_->metadata; }

double Student::Train(const PairSet& frames, const std::vector<std::vector<Box>>& boxes, const TrainOptions& options,
                      const std::function<void(const EpochProgress&)>& progress) {
  if (std::string error; !options.IsValid(&error)) throw std::invalid_argument(error);
  impl_->CheckSet(frames);
  if (boxes.size() != frames.size()) throw std::invalid_argument("one list of teacher boxes per frame is needed");
  const int gh = impl_->options.grid_rows, gw = impl_->options.grid_cols;
  // Targets, per frame: objectness gh x gw and boxes gh x gw x 4.
  const size_t cells = static_cast<size_t>(gh) * gw;
  std::vector<float> objectness(frames.size() * cells, 0.f), targets(frames.size() * cells * 4, 0.f);
  std::vector<double> area(cells);
  for (size_t i = 0; i < frames.size(); ++i) {
    std::fill(area.begin(), area.end(), -1.0);
    const double W = frames.widths[i], H = frames.heights[i];
    for (const Box& b : boxes[i]) {
      if (!(b.w > 0 && b.h > 0) || W <= 0 || H <= 0) continue;
      const double cx = std::clamp(b.CenterX() / W, 0.0, 1.0), cy = std::clamp(b.CenterY() / H, 0.0, 1.0);
      const int col = std::min(gw - 1, static_cast<int>(cx * gw)), row = std::min(gh - 1, static_cast<int>(cy * gh));
      const size_t c = static_cast<size_t>(row) * gw + col;
      if (b.Area() <= area[c]) continue;
      area[c] = b.Area();
      objectness[i * cells + c] = 1.f;
      float* t = &targets[(i * cells + c) * 4];
      t[0] = static_cast<float>(cx * gw - col);
      t[1] = static_cast<float>(cy * gh - row);
      t[2] = static_cast<float>(std::clamp(b.w / W, 0.0, 1.0));
      t[3] = static_cast<float>(std::clamp(b.h / H, 0.0, 1.0));
    }
  }
  const TorchThreads threads(ResolveThreads(options.threads));
  StudentNet& net = impl_->net;
  net->train();
  torch::optim::Adam optimizer(net->parameters(), torch::optim::AdamOptions(options.learning_rate));
  UniformRandom order_random(DeriveSeed(options.seed, 1));
  std::vector<size_t> order(frames.size());
  std::iota(order.begin(), order.end(), size_t{0});
  double last = 0;
  for (int epoch = 1; epoch <= options.epochs; ++epoch) {
    const auto t0 = std::chrono::steady_clock::now();
    for (size_t i = order.size(); i > 1; --i) {
      std::swap(order[i - 1], order[static_cast<size_t>(order_random.Int(0, static_cast<int>(i - 1)))]);
    }
    double sum = 0;
    size_t seen = 0;
    for (size_t from = 0; from < order.size(); from += static_cast<size_t>(options.batch_size)) {
      const std::vector<size_t> rows(
          order.begin() + static_cast<std::ptrdiff_t>(from),
          order.begin() + static_cast<std::ptrdiff_t>(std::min(order.size(), from + static_cast<size_t>(options.batch_size))));
      const int64_t n = static_cast<int64_t>(rows.size());
      const torch::Tensor obj = Rows(objectness, cells, rows, {n, gh, gw});
      const torch::Tensor box = Rows(targets, cells * 4, rows, {n, gh, gw, 4});
      optimizer.zero_grad();
      const torch::Tensor loss = StudentLoss(net->forward(impl_->Inputs(frames, rows)), obj, box);
      loss.backward();
      optimizer.step();
      sum += loss.item<double>() * static_cast<double>(n);
      seen += rows.size();
    }
    last = sum / static_cast<double>(seen);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (progress) progress({epoch, options.epochs, last, s > 0 ? static_cast<double>(seen) / s : 0.0});
  }
  net->eval();
  impl_->calibration_shift = 0;
  if (options.calibrate) {
    // Every training frame's boxes, matched to its teacher boxes (student.h).
    StudentPredictOptions every;
    every.min_score = 0;
    const std::vector<std::vector<Detection>> found = Predict(frames, every, options.threads);
    std::vector<double> logits;
    std::vector<int> labels;
    double targets = 0;
    for (size_t i = 0; i < frames.size(); ++i) {
      std::vector<bool> taken(boxes[i].size(), false);
      for (const Box& b : boxes[i]) targets += b.w > 0 && b.h > 0;
      for (const Detection& d : found[i]) {  // in score order (NMSBoxes)
        int match = -1;
        double best = 0.1;
        for (size_t k = 0; k < boxes[i].size(); ++k) {
          const double iou = taken[k] || !(boxes[i][k].w > 0 && boxes[i][k].h > 0) ? 0 : Iou(d.box, boxes[i][k], IouConvention::kContinuous);
          if (iou >= best) {
            best = iou;
            match = static_cast<int>(k);
          }
        }
        if (match >= 0) taken[static_cast<size_t>(match)] = true;
        const double p = std::clamp(static_cast<double>(d.score), 1e-7, 1 - 1e-7);
        logits.push_back(std::log(p / (1 - p)));
        labels.push_back(match >= 0 ? 1 : 0);
      }
    }
    torch::NoGradGuard no_grad;
    impl_->calibration_shift = F1Threshold(logits, labels, targets);
    net->ObjectnessBias().sub_(impl_->calibration_shift);
  }
  return last;
}

std::vector<std::vector<Detection>> Student::Predict(const PairSet& inputs, const StudentPredictOptions& options,
                                                     int threads) const {
  if (std::string error; !options.IsValid(&error)) throw std::invalid_argument(error);
  impl_->CheckSet(inputs);
  const TorchThreads scope(ResolveThreads(threads));
  torch::NoGradGuard no_grad;
  impl_->net->eval();
  const int gh = impl_->options.grid_rows, gw = impl_->options.grid_cols;
  std::vector<std::vector<Detection>> out;
  constexpr size_t kBatch = 64;
  for (size_t from = 0; from < inputs.size(); from += kBatch) {
    std::vector<size_t> rows;
    for (size_t i = from; i < std::min(inputs.size(), from + kBatch); ++i) rows.push_back(i);
    const torch::Tensor y = torch::sigmoid(impl_->net->forward(impl_->Inputs(inputs, rows))).contiguous();
    if (!torch::isfinite(y).all().item<bool>()) {
      throw InputError(impl_->source.empty() ? "the student" : impl_->source, "",
                       "gives outputs that are not finite numbers (corrupted weights?)");
    }
    const float* v = y.data_ptr<float>();
    for (size_t r = 0; r < rows.size(); ++r) {
      const double W = inputs.widths[rows[r]], H = inputs.heights[rows[r]];
      std::vector<cv::Rect2d> rects;
      std::vector<float> scores;
      for (int row = 0; row < gh; ++row) {
        for (int col = 0; col < gw; ++col) {
          const float* c = v + ((r * gh + row) * gw + col) * 5;
          if (c[0] < options.min_score) continue;
          const double cx = (col + c[1]) / gw * W, cy = (row + c[2]) / gh * H, w = c[3] * W, h = c[4] * H;
          const double x0 = std::clamp(cx - w / 2, 0.0, W), y0 = std::clamp(cy - h / 2, 0.0, H);
          const double x1 = std::clamp(cx + w / 2, 0.0, W), y1 = std::clamp(cy + h / 2, 0.0, H);
          rects.emplace_back(x0, y0, x1 - x0, y1 - y0);
          scores.push_back(c[0]);
        }
      }
      std::vector<int> keep;
      cv::dnn::NMSBoxes(rects, scores, static_cast<float>(options.min_score), static_cast<float>(options.nms_iou), keep,
                        1.f, options.max_boxes);
      std::vector<Detection> dets;
      for (const int k : keep) {
        Detection d;
        d.box = Box{rects[static_cast<size_t>(k)].x, rects[static_cast<size_t>(k)].y, rects[static_cast<size_t>(k)].width,
                    rects[static_cast<size_t>(k)].height};
        d.score = scores[static_cast<size_t>(k)];
        d.label = 0;
        dets.push_back(d);
      }
      out.push_back(std::move(dets));
    }
  }
  return out;
}

void Student::Save(const std::string& path, const std::string& metadata) const {
  SaveModel(path, *impl_->net, "student",
            InputJson(impl_->input, {{"image_input", impl_->options.input == StudentInput::kImage ? 1 : 0},
                                     {"grid_rows", impl_->options.grid_rows},
                                     {"grid_cols", impl_->options.grid_cols},
                                     {"spatial_head", impl_->options.head == StudentHead::kSpatial ? 1 : 0}}),
            metadata);
  impl_->metadata = metadata;
}

Student Student::Load(const std::string& path) {
  ModelFile file = OpenModel(path, "student");
  // "spatial_head" is absent from files written before the spatial head:
  // they hold the flat one.
  std::map<std::string, int> extra = {{"image_input", 0}, {"grid_rows", 0}, {"grid_cols", 0}, {"spatial_head", 0}};
  const InputOptions in = ParseInputJson(file.input_json, path, &extra, {"spatial_head"});
  StudentOptions o;
  o.input = extra["image_input"] ? StudentInput::kImage : StudentInput::kAudio;
  o.grid_rows = extra["grid_rows"];
  o.grid_cols = extra["grid_cols"];
  if (extra["spatial_head"] != 0 && extra["spatial_head"] != 1) {
    throw InputError(path, "avdet.input", "spatial_head: expected 0 (flat) or 1 (spatial)");
  }
  o.head = extra["spatial_head"] ? StudentHead::kSpatial : StudentHead::kFlat;
  if (std::string error; !o.IsValid(&error)) throw InputError(path, "avdet.input", error);
  Student s(in, o, 0);
  RestoreModel(file, *s.impl_->net, path);
  s.impl_->metadata = file.metadata;
  s.impl_->source = path;
  s.impl_->net->eval();
  return s;
}

}  // namespace avdet::models
