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
// command line itself cannot be parsed (an unknown option, a missing one).
#include <CLI/CLI.hpp>
#include <dlfcn.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <iostream>
#include <string>

#include "avdet/cli/commands.h"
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

}  // namespace

int main(int argc, char** argv) {
  // Temporaries are removed if the run is interrupted (before any thread starts).
  avdet::InstallInterruptCleanup();
  CLI::App app{"avdet: evaluate and benchmark moving-vehicle detectors"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "avdet 0.1.0");
  // The closed table of subcommands: built in, then the media module's.
  avdet::cli::AddScoreCommand(app);
  const std::string command = FirstCommand(argc, argv);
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
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;  // --help and --version exit 0
  } catch (const std::exception& e) {
    std::cerr << "avdet: error: " << e.what() << "\n";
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
