// avdet: evaluate and benchmark moving-vehicle detectors.
//
// The commands that need OpenCV or libsndfile live in a module,
// libavdet_media_commands.so beside the program, and those that need
// libtorch in another, libavdet_model_commands.so (built where libtorch is
// found); each is loaded only when one of its commands (or the full help)
// is asked for, so that `avdet score` starts without loading those
// libraries.
//
// Exit status: 0 on success; 1 when a run fails (malformed or missing input,
// an option value out of range, an output that cannot be written), with one
// message naming the file, the position and what was expected (a failed
// write to standard output included); 2 when the
// command line itself cannot be parsed (an unknown command or option, a
// missing one). An option or a list entry given twice is refused as an
// option value out of range is (cli/option_repeats.h): exit status 1.
#include <CLI/CLI.hpp>
#include <dlfcn.h>
#include <malloc.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "avdet/cli/commands.h"
#include "avdet/cli/option_repeats.h"
#include "avdet/core/error.h"
#include "avdet/io/output_files.h"

namespace {

// The first argument that is not an option, or "".
std::string FirstCommand(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (argv[i][0] != '-') return argv[i];
  }
  return "";
}

template <size_t N>
bool IsOneOf(const std::string& name, const char* const (&commands)[N]) {
  for (const char* command : commands) {
    if (name == command) return true;
  }
  return false;
}

// Edits (insertions, deletions, substitutions, swaps of two neighbours)
// from `a` to `b`.
size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<std::vector<size_t>> d(a.size() + 1, std::vector<size_t>(b.size() + 1));
  for (size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    for (size_t j = 1; j <= b.size(); ++j) {
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (a[i - 1] != b[j - 1])});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  }
  return d[a.size()][b.size()];
}

// The message for a first argument that names no command: the commands
// within two edits of it (or that it begins), else every command.
std::string UnknownCommand(const std::string& name) {
  std::vector<std::string> all = {"score"};
  for (const char* c : avdet::cli::kMediaCommands) all.emplace_back(c);
  for (const char* c : avdet::cli::kModelCommands) all.emplace_back(c);
  std::vector<std::string> close;
  for (const std::string& c : all) {
    if (EditDistance(name, c) <= 2 || (name.size() >= 2 && c.rfind(name, 0) == 0)) close.push_back(c);
  }
  const auto list = [](const std::vector<std::string>& names, const char* last) {
    std::string out;
    for (size_t k = 0; k < names.size(); ++k) {
      out += (k == 0 ? "" : k + 1 == names.size() ? last : ", ") + ("'" + names[k] + "'");
    }
    return out;
  };
  const std::string shown = "unknown command '" + avdet::PrintableText(name, 40) + "'";
  if (close.empty()) return shown + "; the commands are " + list(all, " and ");
  return shown + "; did you mean " + list(close, " or ") + "?";
}

// Opens the module `file` beside the program (or where it is installed),
// its temporaries joined to the program's for the interrupt handler;
// nullptr (with a message in *error) when it cannot be loaded.
void* OpenModule(const std::string& file, std::string* error) {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  const std::filesystem::path dir = ec ? std::filesystem::path(".") : exe.parent_path();
  std::string tried;
  for (const std::filesystem::path& candidate : {dir / file, dir / AVDET_INSTALLED_MODULE_DIR / file}) {
    void* handle = dlopen(candidate.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
      tried += std::string("\n  ") + dlerror();
      continue;
    }
    using UseFn = void (*)(const avdet::TemporaryRegistryHooks*);
    if (auto use = reinterpret_cast<UseFn>(dlsym(handle, "avdet_use_temporary_registry"))) {
      const avdet::TemporaryRegistryHooks hooks = avdet::ThisTemporaryRegistry();
      use(&hooks);
    }
    return handle;
  }
  *error = "cannot load the commands module " + file + ":" + tried;
  return nullptr;
}

// Loads the module `file` and registers its commands through its function
// `entry`; returns its handle, or nullptr (with a message in *error) when
// it cannot be loaded.
void* AddModuleCommands(CLI::App& app, const std::string& file, const std::string& entry, std::string* error) {
  void* handle = OpenModule(file, error);
  if (!handle) return nullptr;
  using AddFn = void (*)(CLI::App*);
  auto add = reinterpret_cast<AddFn>(dlsym(handle, entry.c_str()));
  if (!add) {
    *error = file + " has no " + entry;
    return nullptr;
  }
  add(&app);
  return handle;
}

// libtorch spreads its work over its own threads (--threads); OpenBLAS
// threads of its own inside them would oversubscribe the cores (the
// student trains 2.4x slower). A user's setting is kept.
void KeepOpenBlasSerial() { setenv("OPENBLAS_NUM_THREADS", "1", /*overwrite=*/0); }

// OpenMP's threads are the program's --threads, whatever the environment
// says. libgomp (libtorch's OpenMP, and OpenCV's) reads OMP_NUM_THREADS and
// OMP_THREAD_LIMIT once, when it is loaded with a module, after this runs:
// OMP_NUM_THREADS=100000 would have its first parallel region start (or
// fail to start, and abort) that many threads before libtorch is told
// --threads, and a limit would quietly cap --threads. Without them libgomp
// starts one thread per core, and each job sets its count from --threads.
void IgnoreOpenMpEnvironment() {
  unsetenv("OMP_NUM_THREADS");
  unsetenv("OMP_THREAD_LIMIT");
}

// Where the program runs on glibc's malloc (under the sanitizers, and with
// -DAVDET_JEMALLOC=OFF; otherwise jemalloc serves every allocation and
// these settings change nothing): glibc's malloc gives the top of its heap back to the system whenever
// more than the trim threshold lies free there, serves every block above
// the mmap threshold with pages of its own that it unmaps when freed, and
// moves both thresholds with the size of the largest block freed. Freed
// pages are faulted in again when next used. A run that differences frames
// allocates and frees same-sized images each pair (OpenCV's buffers go
// through malloc), and once some larger block had been freed (a measuring
// pass before the run) every pair's images landed on trimmed pages again:
// framediff over 176 pairs of 640 x 480 measured 0.51 s without a pass
// before it and 0.83 s with one; with 64 MiB kept at the top, 0.42 s and
// 0.45 s. Setting any of these options stops glibc moving the others, so
// all three are set: with the top pad alone, the mmap threshold stayed at
// 128 KiB and each of libtorch's activations (a teacher's batch: 5.8 MB)
// was mapped and unmapped per step, 7 times slower (8 epochs of the main
// job's teacher, one thread: 139 s against 19 s; docs/models.md, "Speed").
// Untouched padding costs no memory.
void TuneHeap() {
  mallopt(M_MMAP_THRESHOLD, 32 << 20);  // glibc's largest (64-bit)
  mallopt(M_TRIM_THRESHOLD, 128 << 20);
  mallopt(M_TOP_PAD, 64 << 20);
}

}  // namespace

int main(int argc, char** argv) {
  // Temporaries are removed if the run is interrupted (before any thread starts).
  avdet::InstallInterruptCleanup();
  IgnoreOpenMpEnvironment();  // before any module (and libgomp) is loaded
  TuneHeap();
  CLI::App app{"avdet: evaluate and benchmark moving-vehicle detectors"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "avdet 0.1.0");
  // The closed table of subcommands: built in, then the media module's.
  avdet::cli::AddScoreCommand(app);
  const std::string command = FirstCommand(argc, argv);
  if (!command.empty() && command != "score" && !IsOneOf(command, avdet::cli::kMediaCommands) &&
      !IsOneOf(command, avdet::cli::kModelCommands)) {
    std::cerr << "avdet: error: " << UnknownCommand(command) << " (avdet --help lists them)\n";
    return 2;
  }
  // The main job trains the reference models where their module is built
  // (without it, its AV-Det rows come from --row alone).
  void* model_stage = nullptr;
  if (command == "reproduce") {
    KeepOpenBlasSerial();
    std::string unused;
    if (void* models = OpenModule("libavdet_model_commands.so", &unused)) {
      model_stage = dlsym(models, "avdet_reproduce_models");
    }
  }
  if (command.empty() || IsOneOf(command, avdet::cli::kMediaCommands)) {
    std::string error;
    void* media = AddModuleCommands(app, "libavdet_media_commands.so", "avdet_add_media_commands", &error);
    if (!media && !command.empty()) {
      std::cerr << "avdet: error: " << error << "\n";
      return 1;
    }
    using UseStageFn = void (*)(void*);
    if (media && model_stage) {
      if (auto use = reinterpret_cast<UseStageFn>(dlsym(media, "avdet_use_model_stage"))) use(model_stage);
    }
  }
  if (command.empty() || IsOneOf(command, avdet::cli::kModelCommands)) {
    KeepOpenBlasSerial();
    std::string error;
    if (!AddModuleCommands(app, "libavdet_model_commands.so", "avdet_add_model_commands", &error) &&
        !command.empty()) {
      std::cerr << "avdet: error: " << error << " (the reference models need libtorch: scripts/install-deps.sh, "
                   "then rebuild)\n";
      return 1;
    }
  }
  // Nothing given twice (cli/option_repeats.h), in every command.
  avdet::cli::RefuseRepeats(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;  // --help and --version exit 0
  } catch (const std::exception& e) {
    std::cerr << "avdet: error: " << avdet::BoundedMessage(e.what()) << "\n";
    return 1;
  }
  // What was printed must have been written: a full disk or a closed pipe
  // on standard output is a failed run.
  errno = 0;
  std::cout.flush();
  if (!std::cout || std::fflush(stdout) != 0 || std::ferror(stdout)) {
    const int reason = errno;
    std::cerr << "avdet: error: standard output: write failed" << (reason ? std::string(": ") + std::strerror(reason) : "")
              << "\n";
    return 1;
  }
  return 0;
}
