#include "avdet/pipelines/models.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <stdexcept>

#include "avdet/core/error.h"
#include "avdet/io/atomic_file.h"
#include "avdet/io/npy_writer.h"
#include "avdet/io/output_files.h"

namespace avdet {
namespace {

namespace fs = std::filesystem;

// `out` may be replaced: absent, or an avdet teacher model.
void RefuseForeignModel(const std::string& out) {
  std::error_code ec;
  if (!fs::exists(out, ec)) return;
  if (fs::is_directory(out, ec)) throw InputError(out, "", "is a folder; --out names the model file to write");
  try {
    (void)models::Teacher::Load(out);
  } catch (const InputError&) {
    throw InputError(out, "", "exists and is not an avdet model: not replaced (remove it or choose another --out)");
  }
}

}  // namespace

bool TrainTeacherOptions::IsValid(std::string* error) const {
  if (out.empty()) return Invalid(error, "a model file to write is required (--out)");
  if (embedding < 1 || embedding > 1024) return Invalid(error, "embedding: expected 1 to 1024");
  return pairs.IsValid(error) && train.IsValid(error);
}

TrainTeacherResult TrainTeacher(const TrainTeacherOptions& options,
                                const std::function<void(const models::EpochProgress&)>& progress) {
  if (std::string error; !options.IsValid(&error)) throw std::invalid_argument(error);
  RefuseOutputOverInput(options.out, {options.pairs.dataset});
  RefuseForeignModel(options.out);
  const models::PairSet pairs = models::LoadTrainingPairs(options.pairs);
  models::Teacher teacher(options.pairs.input, options.embedding, options.train.seed);
  TrainTeacherResult result;
  result.pairs = pairs.size();
  result.positives = pairs.positives();
  result.loss = teacher.Train(pairs, options.train, progress);
  nlohmann::json meta;
  meta["kind"] = "teacher";
  meta["dataset"] = fs::absolute(options.pairs.dataset).lexically_normal().string();
  meta["recordings"] = pairs.recordings;
  meta["labels"] = options.pairs.oracle ? "oracle (labels.txt)" : "volume heuristic";
  meta["heuristic"] = {{"positive_fraction", options.pairs.heuristic.positive_fraction},
                       {"negative_fraction", options.pairs.heuristic.negative_fraction}};
  meta["pairs"] = pairs.size();
  meta["positives"] = result.positives;
  meta["channels"] = options.pairs.input.channels;
  meta["snr_db"] = options.pairs.input.snr_db ? nlohmann::json(*options.pairs.input.snr_db) : nlohmann::json(nullptr);
  meta["embedding"] = options.embedding;
  meta["train"] = {{"epochs", options.train.epochs},
                   {"batch_size", options.train.batch_size},
                   {"learning_rate", options.train.learning_rate},
                   {"seed", options.train.seed},
                   {"threads", models::ResolveThreads(options.train.threads)},
                   {"cross_negatives", options.train.cross_negatives}};
  meta["final_loss"] = result.loss;
  result.metadata = meta.dump();
  teacher.Save(options.out, result.metadata);
  return result;
}

bool PredictTeacherOptions::IsValid(std::string* error) const {
  if (model.empty()) return Invalid(error, "a model file is required (--model)");
  if (dataset.empty()) return Invalid(error, "a dataset is required (--dataset)");
  if (out.empty()) return Invalid(error, "a heatmap folder to write is required (--out)");
  if (threads < 0 || threads > 64) return Invalid(error, "threads: expected 0 to 64");
  models::InputOptions probe;
  if (!channels.empty()) probe.channels = channels;
  probe.snr_db = snr_db;
  return probe.IsValid(error) && times.IsValid(error);
}

PredictTeacherResult PredictTeacher(const PredictTeacherOptions& options) {
  if (std::string error; !options.IsValid(&error)) throw std::invalid_argument(error);
  RefuseOutputOverInput(options.out, {options.model, options.dataset});
  const models::Teacher teacher = models::Teacher::Load(options.model);
  models::InputOptions input = teacher.input();
  if (!options.channels.empty() && options.channels != input.channels) {
    auto list = [](const std::vector<int>& v) {
      std::string s;
      for (const int k : v) s += (s.empty() ? "" : ",") + std::to_string(k);
      return s;
    };
    throw InputError(options.model, "", "was trained on microphones " + list(input.channels) + ", not " +
                                            list(options.channels) + " as asked");
  }
  if (options.snr_db) input.snr_db = options.snr_db;
  RefuseForeignFolder(options.out);
  const models::PairSet inputs = models::LoadTestInputs(options.dataset, input, options.times, options.only);
  const std::vector<cv::Mat> maps = teacher.Heatmaps(inputs, options.threads);
  OutputFolder folder(options.out, "predict teacher");
  for (size_t i = 0; i < maps.size(); ++i) {
    const fs::path file = fs::path(folder.work()) / (inputs.keys[i] + ".npy");
    fs::create_directories(file.parent_path());
    WriteFileAtomically(file.string(), NpyFloat32(maps[i].rows, maps[i].cols, maps[i].ptr<float>()));
  }
  folder.Commit();
  return {maps.size(), folder.path()};
}

}  // namespace avdet
