#include "avdet/models/torch_util.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <sstream>

#include "avdet/core/error.h"
#include "avdet/io/atomic_file.h"
#include "avdet/models/teacher.h"

namespace avdet::models {
namespace {

constexpr const char* kKindKey = "avdet.kind";
constexpr const char* kInputKey = "avdet.input";
constexpr const char* kMetadataKey = "avdet.metadata";

}  // namespace

TorchThreads::TorchThreads(int threads) : before_(torch::get_num_threads()) { torch::set_num_threads(threads); }
TorchThreads::~TorchThreads() { torch::set_num_threads(before_); }

torch::Tensor Rows(const std::vector<float>& data, size_t per, const std::vector<size_t>& rows,
                   std::vector<int64_t> shape) {
  torch::Tensor t = torch::empty(shape, torch::kFloat32);
  float* out = t.data_ptr<float>();
  for (size_t i = 0; i < rows.size(); ++i) std::copy_n(data.data() + rows[i] * per, per, out + i * per);
  return t;
}

void SaveModel(const std::string& path, torch::nn::Module& module, const std::string& kind,
               const std::string& input_json, const std::string& metadata) {
  torch::serialize::OutputArchive archive;
  for (const auto& p : module.named_parameters()) archive.write(p.key(), p.value());
  for (const auto& b : module.named_buffers()) archive.write(b.key(), b.value(), /*is_buffer=*/true);
  archive.write(kKindKey, c10::IValue(kind));
  archive.write(kInputKey, c10::IValue(input_json));
  archive.write(kMetadataKey, c10::IValue(metadata));
  std::ostringstream bytes;
  archive.save_to(bytes);
  WriteFileAtomically(path, bytes.str());
}

ModelFile OpenModel(const std::string& path, const std::string& kind) {
  const std::string not_one = "not an avdet " + kind + " model (write one with `avdet train " + kind + "`)";
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path, "", "cannot open: no such model file");
  ModelFile file;
  c10::IValue k, input, metadata;
  try {
    file.archive.load_from(path);
  } catch (const c10::Error&) {
    throw InputError(path, "", not_one);
  }
  try {
    if (!file.archive.try_read(kKindKey, k) || !k.isString()) throw InputError(path, "", not_one);
    if (k.toStringRef() != kind) {
      throw InputError(path, kKindKey, "a " + k.toStringRef() + " model, where a " + kind + " model was expected");
    }
    if (!file.archive.try_read(kInputKey, input) || !input.isString() ||
        !file.archive.try_read(kMetadataKey, metadata) || !metadata.isString()) {
      throw InputError(path, "", not_one + ": its options are missing");
    }
  } catch (const c10::Error&) {
    throw InputError(path, "", not_one);
  }
  file.input_json = input.toStringRef();
  file.metadata = metadata.toStringRef();
  return file;
}

std::string ModelKind(const std::string& path) {
  torch::serialize::InputArchive archive;
  c10::IValue kind;
  try {
    archive.load_from(path);
    if (archive.try_read(kKindKey, kind) && kind.isString()) return kind.toStringRef();
  } catch (const c10::Error&) {
  }
  throw InputError(path, "", "not an avdet model");
}

void RestoreModel(ModelFile& file, torch::nn::Module& module, const std::string& path) {
  try {
    torch::NoGradGuard no_grad;
    auto restore = [&](const std::string& key, torch::Tensor value) {
      torch::Tensor stored;
      if (!file.archive.try_read(key, stored) || !stored.sizes().equals(value.sizes()) ||
          stored.scalar_type() != value.scalar_type()) {
        throw InputError(path, key, "missing or of the wrong shape");
      }
      value.copy_(stored);
    };
    for (auto& p : module.named_parameters()) restore(p.key(), p.value());
    for (auto& b : module.named_buffers()) restore(b.key(), b.value());
  } catch (const c10::Error&) {
    throw InputError(path, "", "its weights cannot be read");
  }
}

std::string InputJson(const InputOptions& in, const std::map<std::string, int>& extra) {
  nlohmann::json j;
  j["channels"] = in.channels;
  j["image_width"] = in.image_width;
  j["image_height"] = in.image_height;
  j["spec_bins"] = in.spec_bins;
  j["spec_frames"] = in.spec_frames;
  j["snr_db"] = in.snr_db ? nlohmann::json(*in.snr_db) : nlohmann::json(nullptr);
  j["noise_seed"] = in.noise_seed;
  for (const auto& [key, value] : extra) j[key] = value;
  return j.dump();
}

InputOptions ParseInputJson(const std::string& text, const std::string& path, std::map<std::string, int>* extra) {
  InputOptions in;
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    in.channels = j.at("channels").get<std::vector<int>>();
    in.image_width = j.at("image_width").get<int>();
    in.image_height = j.at("image_height").get<int>();
    in.spec_bins = j.at("spec_bins").get<int>();
    in.spec_frames = j.at("spec_frames").get<int>();
    if (!j.at("snr_db").is_null()) in.snr_db = j.at("snr_db").get<double>();
    in.noise_seed = j.at("noise_seed").get<uint64_t>();
    for (auto& [key, value] : *extra) value = j.at(key).get<int>();
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, kInputKey, std::string("malformed options: ") + e.what());
  }
  if (std::string error; !in.IsValid(&error)) throw InputError(path, kInputKey, "options out of range: " + error);
  return in;
}

}  // namespace avdet::models
