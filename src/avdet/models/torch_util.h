// What the reference models share in libtorch (internal: included by
// models/*.cc and the tests only): thread scopes, batches from planar
// float blocks, and model files (a torch::serialize archive holding a
// module's parameters and buffers, "avdet.kind", "avdet.input" and
// "avdet.metadata").
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "avdet/models/pairs.h"

namespace avdet::models {

// libtorch's intra-op threads set to `threads` for the scope's life.
class TorchThreads {
 public:
  explicit TorchThreads(int threads);
  ~TorchThreads();
  TorchThreads(const TorchThreads&) = delete;
  TorchThreads& operator=(const TorchThreads&) = delete;

 private:
  int before_;
};

// `make()` called with libtorch's default generator seeded by `seed`, under
// one process-wide lock: modules built on several threads at once (the main
// job trains its models side by side) each draw their initial weights from
// their own seed, never from a generator another thread has reseeded or
// drawn from. Nothing else in the models draws from that generator.
std::mutex& DefaultGeneratorMutex();
template <class Make>
auto Seeded(uint64_t seed, Make&& make) {
  const std::lock_guard<std::mutex> lock(DefaultGeneratorMutex());
  torch::manual_seed(seed);
  return make();
}

// The rows `rows` of a block of `per` floats each, as a tensor of `shape`
// (shape[0] == rows.size()).
torch::Tensor Rows(const std::vector<float>& data, size_t per, const std::vector<size_t>& rows,
                   std::vector<int64_t> shape);

// Writes `module`'s parameters and buffers with the three strings
// atomically to `path` (throws OutputError).
void SaveModel(const std::string& path, torch::nn::Module& module, const std::string& kind,
               const std::string& input_json, const std::string& metadata);

// A model file's archive and strings; throws InputError naming `path` when
// it is not an avdet model of `kind`.
struct ModelFile {
  torch::serialize::InputArchive archive;
  std::string input_json;
  std::string metadata;
};
ModelFile OpenModel(const std::string& path, const std::string& kind);

// Copies the file's tensors into `module` (every parameter and buffer must
// be there with its shape); throws InputError naming `path`.
void RestoreModel(ModelFile& file, torch::nn::Module& module, const std::string& path);

// The input options and named whole numbers (the architecture's) as the
// JSON text of "avdet.input", and back: ParseInputJson fills each key of
// *extra that the text holds and throws InputError naming `path` for a
// malformed text, a missing key (but those of `optional`, which keep their
// value in *extra: keys that files of an earlier version lack) or options
// out of range.
std::string InputJson(const InputOptions& input, const std::map<std::string, int>& extra);
InputOptions ParseInputJson(const std::string& text, const std::string& path, std::map<std::string, int>* extra,
                            const std::set<std::string>& optional = {});

}  // namespace avdet::models
