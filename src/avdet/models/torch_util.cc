#include "avdet/models/torch_util.h"

#include <nlohmann/json.hpp>

#include <array>
#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <iterator>
#include <optional>
#include <sstream>

#include "avdet/core/error.h"
#include "avdet/io/atomic_file.h"
#include "avdet/io/input_file.h"
#include "avdet/io/json_text.h"
#include "avdet/models/teacher.h"

namespace avdet::models {
namespace {

constexpr const char* kKindKey = "avdet.kind";
constexpr const char* kInputKey = "avdet.input";
constexpr const char* kMetadataKey = "avdet.metadata";

// The most bytes a model file may have (the reference models are a few MB).
constexpr long long kMaxModelBytes = 1LL << 31;

// CRC-32 (ISO-HDLC, as zip files hold it) of `size` bytes.
uint32_t ModelArchiveCrc32(const char* data, size_t size) {
  static const std::array<uint32_t, 256> table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  uint32_t crc = 0xFFFFFFFFu;
  for (size_t i = 0; i < size; ++i) crc = table[(crc ^ static_cast<uint8_t>(data[i])) & 0xFFu] ^ (crc >> 8);
  return crc ^ 0xFFFFFFFFu;
}

// Little-endian fields of a zip archive, every read bounds-checked.
class ModelArchiveBytes {
 public:
  ModelArchiveBytes(const std::string& bytes, const std::string& path) : bytes_(bytes), path_(path) {}
  uint64_t At(uint64_t offset, int width, const std::string& where) const {
    if (offset > bytes_.size() || bytes_.size() - offset < static_cast<uint64_t>(width)) Truncated(where);
    uint64_t v = 0;
    for (int i = width - 1; i >= 0; --i) v = (v << 8) | static_cast<uint8_t>(bytes_[offset + static_cast<uint64_t>(i)]);
    return v;
  }
  [[noreturn]] void Truncated(const std::string& where) const {
    throw InputError(path_, where, "ends inside the model archive: the file is truncated or corrupted");
  }
  [[noreturn]] void Corrupted(const std::string& where, const std::string& what) const {
    throw InputError(path_, where, what + ": the file is corrupted");
  }
  size_t size() const { return bytes_.size(); }
  const char* data() const { return bytes_.data(); }

 private:
  const std::string& bytes_;
  const std::string& path_;
};

// Checks the zip archive libtorch writes (libtorch itself reads it without
// its CRCs): the end record, every entry's place inside the file, and the
// CRC-32 of every stored entry. Throws InputError naming `path`.
void CheckModelArchive(const std::string& bytes, const std::string& path, const std::string& not_one) {
  const ModelArchiveBytes z(bytes, path);
  // The end of central directory record: within the last 64 KiB + 22 bytes.
  constexpr uint64_t kEndSize = 22;
  if (z.size() < kEndSize) throw InputError(path, "", not_one + " (" + std::to_string(z.size()) + " bytes: truncated?)");
  uint64_t end = z.size() - kEndSize;
  const uint64_t lowest = z.size() > kEndSize + 65535 ? z.size() - kEndSize - 65535 : 0;
  while (z.At(end, 4, "end record") != 0x06054b50u) {
    if (end == lowest) {
      throw InputError(path, "", not_one + " (no zip end record: the file is truncated or is not a model archive)");
    }
    --end;
  }
  uint64_t entries = z.At(end + 10, 2, "end record"), directory = z.At(end + 16, 4, "end record");
  if (entries == 0xFFFF || directory == 0xFFFFFFFFu) {  // zip64
    if (end < 20 || z.At(end - 20, 4, "zip64 locator") != 0x07064b50u) z.Corrupted("end record", "no zip64 locator");
    const uint64_t record = z.At(end - 20 + 8, 8, "zip64 locator");
    if (z.At(record, 4, "zip64 end record") != 0x06064b50u) z.Corrupted("zip64 end record", "bad signature");
    entries = z.At(record + 32, 8, "zip64 end record");
    directory = z.At(record + 48, 8, "zip64 end record");
  }
  uint64_t at = directory;
  for (uint64_t e = 0; e < entries; ++e) {
    const std::string where = "entry " + std::to_string(e);
    if (z.At(at, 4, where) != 0x02014b50u) z.Corrupted(where, "bad central directory signature");
    const uint64_t method = z.At(at + 10, 2, where), crc = z.At(at + 16, 4, where);
    uint64_t size = z.At(at + 20, 4, where), raw = z.At(at + 24, 4, where), local = z.At(at + 42, 4, where);
    const uint64_t name_length = z.At(at + 28, 2, where), extra_length = z.At(at + 30, 2, where),
                   comment_length = z.At(at + 32, 2, where);
    if (at + 46 + name_length > z.size()) z.Truncated(where);
    const std::string name(z.data() + at + 46, name_length);
    const std::string named = "entry \"" + name + "\"";
    // Sizes and offset too large for 32 bits are in the zip64 extra field.
    for (uint64_t x = at + 46 + name_length; x + 4 <= at + 46 + name_length + extra_length;) {
      const uint64_t id = z.At(x, 2, named), length = z.At(x + 2, 2, named);
      if (id == 0x0001) {
        uint64_t f = x + 4;
        if (raw == 0xFFFFFFFFu) raw = z.At(f, 8, named), f += 8;
        if (size == 0xFFFFFFFFu) size = z.At(f, 8, named), f += 8;
        if (local == 0xFFFFFFFFu) local = z.At(f, 8, named);
      }
      x += 4 + length;
    }
    if (z.At(local, 4, named) != 0x04034b50u) z.Corrupted(named, "bad local header signature");
    const uint64_t data = local + 30 + z.At(local + 26, 2, named) + z.At(local + 28, 2, named);
    if (data > z.size() || z.size() - data < size) z.Truncated(named);
    if (method == 0 && ModelArchiveCrc32(z.data() + data, size) != crc) z.Corrupted(named, "CRC-32 mismatch");
    at += 46 + name_length + extra_length + comment_length;
  }
}

// The bytes of the model file `path`, its archive checked (InputError
// naming it: missing, a folder, a device, too large, truncated, corrupted).
std::string ReadModelFile(const std::string& path, const std::string& not_one) {
  std::ifstream in = OpenInputFile(path, "a model file", /*binary=*/true);
  const long long size = InputFileSize(path);
  if (size > kMaxModelBytes) {
    throw InputError(path, "", "is " + std::to_string(size) + " bytes, more than a model file may have (2 GiB)");
  }
  std::string bytes;
  char buffer[1 << 16];
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
    bytes.append(buffer, static_cast<size_t>(in.gcount()));
    if (bytes.size() > static_cast<size_t>(kMaxModelBytes)) {
      throw InputError(path, "", "more than a model file may have (2 GiB)");
    }
  }
  if (in.bad()) throw InputError(path, "", "read failed");
  CheckModelArchive(bytes, path, not_one);
  return bytes;
}

}  // namespace

TorchThreads::TorchThreads(int threads) : before_(torch::get_num_threads()) { torch::set_num_threads(threads); }
TorchThreads::~TorchThreads() { torch::set_num_threads(before_); }

std::mutex& DefaultGeneratorMutex() {
  static std::mutex mutex;
  return mutex;
}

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
  ModelFile file;
  c10::IValue k, input, metadata;
  std::istringstream bytes(ReadModelFile(path, not_one));
  try {
    file.archive.load_from(bytes);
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
  std::istringstream bytes(ReadModelFile(path, "not an avdet model"));
  try {
    archive.load_from(bytes);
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
      if (stored.is_floating_point() && !torch::isfinite(stored).all().item<bool>()) {
        throw InputError(path, key, "holds a weight that is NaN or infinite: the file is corrupted");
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
  j["audio_features"] = std::string(NameOf(models::kAudioFeatureNames, in.audio_features));
  j["gcc_max_delay_ms"] = in.gcc_max_delay_ms;
  for (const auto& [key, value] : extra) j[key] = value;
  return JsonText(j);
}

InputOptions ParseInputJson(const std::string& text, const std::string& path, std::map<std::string, int>* extra,
                            const std::set<std::string>& optional) {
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
    // A file written before the GCC-PHAT input holds spectrograms.
    if (j.contains("audio_features")) {
      const std::string name = j.at("audio_features").get<std::string>();
      const std::optional<AudioFeatures> features = ValueOf(kAudioFeatureNames, name);
      if (!features) {
        throw InputError(path, std::string(kInputKey) + ".audio_features",
                         "unknown audio features \"" + name + "\" (expected spectrogram or gcc-phat)");
      }
      in.audio_features = *features;
    }
    if (j.contains("gcc_max_delay_ms")) in.gcc_max_delay_ms = j.at("gcc_max_delay_ms").get<double>();
    for (auto& [key, value] : *extra) {
      if (optional.count(key) && !j.contains(key)) continue;
      value = j.at(key).get<int>();
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, kInputKey, std::string("malformed options: ") + e.what());
  }
  if (std::string error; !in.IsValid(&error)) throw InputError(path, kInputKey, "options out of range: " + error);
  return in;
}

}  // namespace avdet::models
