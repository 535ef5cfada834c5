#include "avdet/baselines/detector.h"

#include <nlohmann/json.hpp>
#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>

#include "avdet/core/dataset.h"
#include "avdet/core/error.h"
#include "avdet/io/categories.h"
#include "avdet/io/coco_reader.h"

namespace avdet::baselines {

bool IsSelectedClass(int index, const std::vector<std::string>& classes) {
  if (classes.empty()) return true;
  const auto name = Coco80Categories().NameOf(index);
  return name && std::find(classes.begin(), classes.end(), *name) != classes.end();
}

std::shared_ptr<const ExportedDetections> ReadExportedDetections(
    const DetectorOptions& options, const std::vector<std::string>& keys,
    const std::function<void(const std::string&)>& warn) {
  // The frames as a ground-truth set without boxes, so that the scorer's
  // reader and key rules find each detection's frame.
  std::vector<ImageInfo> images;
  images.reserve(keys.size());
  for (const std::string& key : keys) {
    ImageInfo info;
    info.key = key;
    info.scene = SceneOfKey(key);
    images.push_back(std::move(info));
  }
  std::sort(images.begin(), images.end(), [](const ImageInfo& a, const ImageInfo& b) { return a.key < b.key; });
  GroundTruthSet frames;
  frames.source = GroundTruthSource::kVoc;
  frames.path = "the frames of this run";
  frames.Assign(std::move(images), std::vector<std::vector<Detection>>(keys.size()));
  const CategoryNames names = PredCategoriesFromSpec(options.pred_categories, frames);
  for (const std::string& c : options.classes) {
    bool known = false;
    for (const auto& [id, name] : names.categories) known = known || name == c;
    if (!known) {
      throw std::invalid_argument("detector class \"" + c + "\" is not among " + names.description);
    }
  }
  ResultsReadOptions read;
  read.drop_unknown_images = true;
  read.categories = &names;
  const PredictionSet preds = ReadCocoResults(options.detections, frames, read);
  if (preds.num_dropped_unknown > 0 && warn) {
    warn("dropped " + std::to_string(preds.num_dropped_unknown) + " of " + std::to_string(preds.num_read) +
         " exported detections whose frame is not in this run");
  }
  auto out = std::make_shared<ExportedDetections>();
  for (size_t i = 0; i < frames.NumImages(); ++i) {
    std::vector<Detection>& kept = (*out)[frames.images()[i].key];
    for (const Detection& d : preds.BoxesOf(i)) {
      if (d.score < options.confidence) continue;
      // A detection without category_id is kept, as any class would be.
      if (!options.classes.empty() && d.label != kNoLabel) {
        const std::string& name = preds.class_names.at(static_cast<size_t>(d.label));
        if (std::find(options.classes.begin(), options.classes.end(), name) == options.classes.end()) continue;
      }
      kept.push_back(d);
    }
  }
  return out;
}

namespace {

using DetectorParameter = Parameter<DetectorOptions>;
using T = ParameterType;
constexpr DetectorParameter kDetectorParameters[] = {
    {{"confidence", T::kReal, 0, 1, false, "", "boxes need a score of at least this (model and exported detections)"},
     &DetectorOptions::confidence},
    {{"nms_iou", T::kReal, 0, 1, true, "", "model: non-maximum suppression IoU per class"}, &DetectorOptions::nms_iou},
};

}  // namespace

std::span<const Parameter<DetectorOptions>> DetectorOptions::ParameterTable() { return kDetectorParameters; }

bool DetectorOptions::IsValid(std::string* error) const {
  if (model.empty() == detections.empty()) {
    return Invalid(error, "the detector needs either --model FILE.onnx or --detections FILE.json");
  }
  if (input_size < 8 || input_size > kMaxDetectorInput) {
    return Invalid(error, "detector input size: expected 8 to " + std::to_string(kMaxDetectorInput) + " pixels, found " +
                              std::to_string(input_size));
  }
  for (const BoundParameter& p : Bind(ParameterTable(), *this)) {
    if (std::string problem = CheckParameter(p); !problem.empty()) return Invalid(error, "detector " + problem);
  }
  return true;
}

std::vector<Detection> DecodeYolo(const cv::Mat& output, double scale, double pad_x, double pad_y,
                                  const DetectorOptions& options, const std::string& model_name) {
  // Rows of (cx, cy, w, h, [objectness], classes...), one per candidate.
  cv::Mat rows;
  bool has_objectness = false;
  const int dims = output.dims;
  auto shape = [&] {
    std::string s = "(";
    for (int i = 0; i < dims; ++i) s += (i ? ", " : "") + std::to_string(output.size[i]);
    return s + ")";
  };
  if (dims == 3 && output.size[0] == 1 && output.size[2] == 85) {
    rows = cv::Mat(output.size[1], 85, CV_32F, const_cast<uchar*>(output.data));
    has_objectness = true;
  } else if (dims == 3 && output.size[0] == 1 && output.size[1] == 84 && output.size[2] != 84) {
    cv::Mat m(84, output.size[2], CV_32F, const_cast<uchar*>(output.data));
    cv::transpose(m, rows);
  } else if (dims == 3 && output.size[0] == 1 && output.size[2] == 84) {
    rows = cv::Mat(output.size[1], 84, CV_32F, const_cast<uchar*>(output.data));
  } else {
    throw InputError(model_name, "", "output shape " + shape() +
                                         " is not a YOLO export the decoder knows ((1, N, 85), (1, 84, N) or (1, N, 84))");
  }
  const int first_class = has_objectness ? 5 : 4;
  std::vector<cv::Rect2d> boxes;
  std::vector<float> scores;
  std::vector<int> classes;
  for (int r = 0; r < rows.rows; ++r) {
    const float* p = rows.ptr<float>(r);
    int best = -1;
    float best_score = 0;
    for (int c = 0; c < 80; ++c) {
      if (p[first_class + c] > best_score) {
        best_score = p[first_class + c];
        best = c;
      }
    }
    const double score = has_objectness ? p[4] * best_score : best_score;
    if (best < 0 || score < options.confidence) continue;
    if (!IsSelectedClass(best, options.classes)) continue;
    const double w = p[2] / scale, h = p[3] / scale;
    const double x = (p[0] - pad_x) / scale - w / 2, y = (p[1] - pad_y) / scale - h / 2;
    boxes.emplace_back(x, y, w, h);
    scores.push_back(static_cast<float>(score));
    classes.push_back(best);
  }
  // Non-maximum suppression within each class.
  std::vector<int> keep;
  for (int c = 0; c < 80; ++c) {
    std::vector<cv::Rect2d> class_boxes;
    std::vector<float> class_scores;
    std::vector<int> index;
    for (size_t i = 0; i < boxes.size(); ++i) {
      if (classes[i] != c) continue;
      class_boxes.push_back(boxes[i]);
      class_scores.push_back(scores[i]);
      index.push_back(static_cast<int>(i));
    }
    if (class_boxes.empty()) continue;
    std::vector<int> kept;
    cv::dnn::NMSBoxes(class_boxes, class_scores, static_cast<float>(options.confidence),
                      static_cast<float>(options.nms_iou), kept);
    for (int k : kept) keep.push_back(index[static_cast<size_t>(k)]);
  }
  std::sort(keep.begin(), keep.end(), [&](int a, int b) { return scores[static_cast<size_t>(a)] > scores[static_cast<size_t>(b)]; });
  std::vector<Detection> out;
  for (int i : keep) {
    Detection d;
    d.box = Box{boxes[static_cast<size_t>(i)].x, boxes[static_cast<size_t>(i)].y,
                std::max(0.0, boxes[static_cast<size_t>(i)].width), std::max(0.0, boxes[static_cast<size_t>(i)].height)};
    d.score = scores[static_cast<size_t>(i)];
    out.push_back(d);
  }
  return out;
}

struct Detector::Impl {
  DetectorOptions options;
  cv::dnn::Net net;
  std::shared_ptr<const ExportedDetections> exported;
};

Detector::Detector(const DetectorOptions& options, std::shared_ptr<const ExportedDetections> exported)
    : impl_(std::make_unique<Impl>()) {
  impl_->options = options;
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  if (!options.model.empty()) {
    try {
      impl_->net = cv::dnn::readNetFromONNX(options.model);
    } catch (const cv::Exception& e) {
      throw InputError(options.model, "", std::string("cannot load the ONNX model: ") + e.what());
    }
    if (impl_->net.empty()) throw InputError(options.model, "", "cannot load the ONNX model");
    return;
  }
  impl_->exported = std::move(exported);
  if (!impl_->exported) throw std::invalid_argument("the detector's exported detections were not read");
}

Detector::~Detector() = default;

std::vector<Detection> Detector::Detect(const cv::Mat& image, const std::string& key) {
  if (impl_->options.model.empty()) {
    const auto it = impl_->exported->find(key);
    return it == impl_->exported->end() ? std::vector<Detection>{} : it->second;
  }
  const int s = impl_->options.input_size;
  const double scale = std::min(static_cast<double>(s) / image.cols, static_cast<double>(s) / image.rows);
  const int w = std::max(1, static_cast<int>(std::round(image.cols * scale)));
  const int h = std::max(1, static_cast<int>(std::round(image.rows * scale)));
  cv::Mat resized, letterbox(s, s, CV_8UC3, cv::Scalar(114, 114, 114));
  cv::resize(image, resized, cv::Size(w, h));
  const int pad_x = (s - w) / 2, pad_y = (s - h) / 2;
  resized.copyTo(letterbox(cv::Rect(pad_x, pad_y, w, h)));
  const cv::Mat blob = cv::dnn::blobFromImage(letterbox, 1.0 / 255.0, cv::Size(s, s), cv::Scalar(), true, false);
  impl_->net.setInput(blob);
  cv::Mat output;
  try {
    output = impl_->net.forward();
  } catch (const cv::Exception& e) {
    throw InputError(impl_->options.model, "", std::string("the model failed to run: ") + e.what());
  }
  return DecodeYolo(output, scale, pad_x, pad_y, impl_->options, impl_->options.model);
}

}  // namespace avdet::baselines
