// COCO ground truth JSON (io/coco_reader.h), read in one pass and in parts
// cut every 64 bytes (CocoGroundTruthParse): the two readings must give the
// same set or the same error. Then scored with its own boxes as
// predictions: every box the reader accepts must be one the metrics take.
#include <algorithm>
#include <cstdlib>
#include <functional>
#include <optional>

#include "avdet/core/split.h"
#include "avdet/io/coco_reader.h"
#include "avdet/metrics/evaluation.h"
#include "fuzz_input.h"

namespace {

bool SameSet(const avdet::GroundTruthSet& a, const avdet::GroundTruthSet& b) {
  if (a.NumImages() != b.NumImages() || a.NumBoxes() != b.NumBoxes() || a.class_names != b.class_names ||
      a.notes != b.notes || a.coco_categories != b.coco_categories) {
    return false;
  }
  for (size_t i = 0; i < a.NumImages(); ++i) {
    const avdet::ImageInfo &x = a.images()[i], &y = b.images()[i];
    if (x.id != y.id || x.key != y.key || x.scene != y.scene || x.width != y.width || x.height != y.height) return false;
    const auto bx = a.BoxesOf(i), by = b.BoxesOf(i);
    if (!std::equal(bx.begin(), bx.end(), by.begin(), by.end())) return false;
  }
  return true;
}

// The set, or the error's message.
std::optional<avdet::GroundTruthSet> Read(const std::function<avdet::GroundTruthSet()>& read, std::string* error) {
  try {
    return read();
  } catch (const avdet::InputError& e) {
    *error = e.what();
    return std::nullopt;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = avdet::fuzz::WriteInput(data, size, "gt_coco.json");
  std::string one_pass_error, parts_error;
  const auto one_pass = Read([&] { return avdet::ReadCocoGroundTruthInOnePass(path); }, &one_pass_error);
  const auto parts = Read(
      [&] { return avdet::CocoGroundTruthParse(path, avdet::CocoGroundTruthParse::kMinChunkBytes).Take(); },
      &parts_error);
  if (one_pass_error != parts_error || one_pass.has_value() != parts.has_value() ||
      (one_pass && !SameSet(*one_pass, *parts))) {
    std::abort();  // the reading in parts is not the one pass
  }
  if (!one_pass) return 0;
  const avdet::GroundTruthSet& gt = *one_pass;
  return avdet::fuzz::Accept([&] {
    std::vector<avdet::Detection> boxes;
    std::vector<uint32_t> image_of;
    for (size_t i = 0; i < gt.NumImages(); ++i) {
      for (const avdet::Detection& d : gt.BoxesOf(i)) {
        boxes.push_back(d);
        image_of.push_back(static_cast<uint32_t>(i));
      }
    }
    avdet::PredictionSet preds;
    preds.Assign(gt.NumImages(), boxes, image_of);
    avdet::EvaluationOptions options;
    options.num_threads = 1;
    avdet::Evaluate(preds, gt, {avdet::FullSplit()}, options);
  });
}
