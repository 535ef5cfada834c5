#include "avdet/io/output_files.h"

#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <string_view>
#include <thread>

#include "avdet/core/error.h"
#include "avdet/core/output_error.h"

namespace avdet {
namespace {

namespace fs = std::filesystem;

std::mutex& RegistryMutex() {
  static std::mutex mutex;
  return mutex;
}

std::set<std::string>& Registry() {
  static std::set<std::string> paths;
  return paths;
}

// True if `inner` is `outer` or lies below it (both made absolute, links resolved
// where they exist).
bool IsInside(const fs::path& inner, const fs::path& outer) {
  std::error_code ec;
  const fs::path a = fs::weakly_canonical(fs::absolute(inner, ec), ec);
  const fs::path b = fs::weakly_canonical(fs::absolute(outer, ec), ec);
  if (ec) return false;
  auto ai = a.begin();
  for (auto bi = b.begin(); bi != b.end(); ++bi, ++ai) {
    if (bi->empty()) continue;  // a trailing separator
    if (ai == a.end() || *ai != *bi) return false;
  }
  return true;
}

void RemoveQuietly(const std::string& path) {
  std::error_code ec;
  fs::remove_all(path, ec);
}

}  // namespace

void RefuseOutputOverInput(const std::string& output, const std::vector<std::string>& inputs,
                           const std::vector<InputDirectory>& directories) {
  std::error_code ec;
  const bool exists = fs::exists(output, ec);
  // Every file under an input folder is an input, whatever its kind.
  std::vector<std::string> all = inputs;
  for (const InputDirectory& dir : directories) all.push_back(dir.path);
  const bool folder = exists && fs::is_directory(output, ec);
  for (const std::string& input : exists ? all : std::vector<std::string>{}) {
    if (input.empty() || !fs::exists(input, ec)) continue;
    if (fs::is_directory(input, ec)) {
      if (IsInside(output, input)) {
        throw InputError(output, "", std::string(folder ? "lies" : "is a file") + " inside " + input +
                                         ", an input of this command; write the output elsewhere");
      }
    } else if (fs::equivalent(output, input, ec)) {
      throw InputError(output, "", "is an input of this command (" + input + "); write the output elsewhere");
    }
    // An output folder is replaced whole: it must not hold an input.
    if (folder && IsInside(input, output)) {
      throw InputError(output, "", "holds " + input +
                                       ", an input of this command, and would be replaced; write the output elsewhere");
    }
  }
  std::string extension = fs::path(output).extension().string();
  for (char& c : extension) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (const InputDirectory& dir : directories) {
    if (dir.path.empty() || !fs::is_directory(dir.path, ec) || !IsInside(output, dir.path)) continue;
    for (const std::string& e : dir.extensions) {
      if (e == extension) {
        throw InputError(output, "", "would be read as an input: it is a " + e + " file inside " + dir.path +
                                         ", which this command reads; write the output elsewhere");
      }
    }
  }
}

void RefuseForeignFolder(const std::string& path, const std::string& command) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return;
  if (!fs::is_directory(path, ec)) {
    throw InputError(path, "", "exists and is not a folder; expected the path of a folder to write");
  }
  const fs::path marker = fs::path(path) / kOutputMarker;
  if (!fs::is_empty(path, ec) && !fs::exists(marker, ec)) {
    throw InputError(path, "",
                     "exists and was not written by avdet (no " + std::string(kOutputMarker) +
                         " inside); choose another output folder, or remove this one yourself");
  }
  if (!command.empty() && fs::exists(marker, ec)) {
    std::ifstream in(marker);
    std::string line;
    std::getline(in, line);
    const std::string expected = "written by avdet " + command;
    if (line != expected) {
      throw InputError(path, "",
                       "holds the output of another command (" + PrintableText(line) + "), not of avdet " + command +
                           ", whose files would mix with it; choose another output folder");
    }
  }
}

OutputFolder::OutputFolder(std::string path, std::string command)
    : path_(std::move(path)), command_(std::move(command)) {
  std::error_code ec;
  const fs::path target(path_);
  if (target.filename().empty()) throw InputError(path_, "", "expected the path of a folder to write");
  RefuseForeignFolder(path_);
  const fs::path parent = target.has_parent_path() ? target.parent_path() : fs::path(".");
  fs::create_directories(parent, ec);
  if (ec) throw InputError(path_, "", "cannot create the folder it goes in: " + ec.message());
  static std::atomic<int> counter{0};
  for (int attempt = 0; attempt < 100; ++attempt) {
    const fs::path work = parent / ("." + target.filename().string() + ".tmp." + std::to_string(::getpid()) + "." +
                                    std::to_string(counter++));
    if (::mkdir(work.c_str(), 0777) == 0) {
      work_ = work.string();
      RegisterTemporary(work_);
      return;
    }
    if (errno != EEXIST) {
      throw InputError(path_, "", std::string("cannot write here: ") + std::strerror(errno) + " in " +
                                      parent.string());
    }
  }
  throw InputError(path_, "", "cannot create a temporary folder beside it");
}

OutputFolder::~OutputFolder() {
  if (!committed_ && !work_.empty()) {
    RemoveQuietly(work_);
    UnregisterTemporary(work_);
  }
}

void OutputFolder::Commit() {
  {
    std::ofstream marker(fs::path(work_) / kOutputMarker);
    marker << "written by avdet " << command_ << "\n";
    if (!marker) throw InputError(path_, "", "cannot write the output marker");
  }
  std::error_code ec;
  const fs::path target(path_);
  std::string old;
  if (fs::exists(target, ec)) {
    if (fs::is_empty(target, ec)) {
      fs::remove(target, ec);
    } else {
      old = work_ + ".old";
      RegisterTemporary(old);
      fs::rename(target, old, ec);
      if (ec) {
        UnregisterTemporary(old);
        throw InputError(path_, "", "cannot move the earlier output aside: " + ec.message());
      }
    }
  }
  fs::rename(work_, target, ec);
  if (ec) {
    if (!old.empty()) {
      std::error_code back;
      fs::rename(old, target, back);  // put the earlier output back
      UnregisterTemporary(old);
    }
    throw InputError(path_, "", "cannot move the new output into place: " + ec.message());
  }
  committed_ = true;
  UnregisterTemporary(work_);
  if (!old.empty()) {
    RemoveQuietly(old);
    UnregisterTemporary(old);
  }
}

namespace {

TemporaryRegistryHooks& ForwardedRegistry() {
  static TemporaryRegistryHooks hooks;
  return hooks;
}

void AddLocal(const std::string& path) {
  std::lock_guard<std::mutex> lock(RegistryMutex());
  Registry().insert(path);
}

void RemoveLocal(const std::string& path) {
  std::lock_guard<std::mutex> lock(RegistryMutex());
  Registry().erase(path);
}

}  // namespace

void RegisterTemporary(const std::string& path) {
  const TemporaryRegistryHooks& forward = ForwardedRegistry();
  forward.add ? forward.add(path) : AddLocal(path);
}

void UnregisterTemporary(const std::string& path) {
  const TemporaryRegistryHooks& forward = ForwardedRegistry();
  forward.remove ? forward.remove(path) : RemoveLocal(path);
}

TemporaryRegistryHooks ThisTemporaryRegistry() { return TemporaryRegistryHooks{&AddLocal, &RemoveLocal}; }

void UseTemporaryRegistry(const TemporaryRegistryHooks& hooks) { ForwardedRegistry() = hooks; }

void InstallInterruptCleanup() {
  static std::once_flag once;
  std::call_once(once, [] {
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    sigaddset(&set, SIGHUP);
    if (pthread_sigmask(SIG_BLOCK, &set, nullptr) != 0) return;
    std::thread([set] {
      int signal = 0;
      if (sigwait(&set, &signal) != 0) return;
      {
        std::lock_guard<std::mutex> lock(RegistryMutex());
        for (const std::string& path : Registry()) RemoveQuietly(path);
        // A thread still writing may have recreated a file: once more.
        for (const std::string& path : Registry()) RemoveQuietly(path);
      }
      ::_exit(128 + signal);
    }).detach();
  });
}

unsigned OutputFileMode(const std::string& target) {
  struct stat existing {};
  if (::stat(target.c_str(), &existing) == 0) return existing.st_mode & 07777u & ~static_cast<unsigned>(S_ISUID | S_ISGID);
  static std::mutex mutex;
  std::lock_guard<std::mutex> lock(mutex);
  const mode_t mask = ::umask(0);
  ::umask(mask);
  return 0666u & ~static_cast<unsigned>(mask);
}

OutputFileTarget ResolveOutputFile(const std::string& path) {
  OutputFileTarget target{path, false};
  for (int links = 0;; ++links) {
    struct stat st {};
    if (::lstat(target.path.c_str(), &st) != 0) return target;  // a file to create
    if (S_ISREG(st.st_mode)) return target;
    if (S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode) || S_ISFIFO(st.st_mode)) {
      target.write_through = true;
      return target;
    }
    if (S_ISDIR(st.st_mode)) {
      throw OutputError(path, target.path == path ? "is a directory; expected the path of a file to write"
                                                  : "leads to the directory " + target.path +
                                                        "; expected the path of a file to write");
    }
    if (!S_ISLNK(st.st_mode)) throw OutputError(path, "is not a regular file (a socket?); expected a file to write");
    if (links == 40) throw OutputError(path, "too many levels of symbolic links");
    std::error_code ec;
    const fs::path to = fs::read_symlink(target.path, ec);
    if (ec) throw OutputError(path, "cannot read the symbolic link: " + ec.message());
    target.path = (to.is_absolute() ? to : fs::path(target.path).parent_path() / to).string();
  }
}

std::string OutputFileTarget::TemporaryName() const {
  static std::atomic<int> counter{0};
  std::error_code ec;
  const fs::path target(path);
  const fs::path dir = write_through ? fs::temp_directory_path(ec)
                       : target.has_parent_path() ? target.parent_path()
                                                  : fs::path(".");
  return (dir / ("." + target.filename().string() + ".tmp." + std::to_string(::getpid()) + "." +
                 std::to_string(counter++)))
      .string();
}

namespace {

// Writes all of `content` to `fd`; false (errno set) on failure.
bool WriteAll(int fd, const char* content, size_t size) {
  size_t written = 0;
  while (written < size) {
    const ssize_t n = ::write(fd, content + written, size - written);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return false;
    written += static_cast<size_t>(n);
  }
  return true;
}

}  // namespace

void WriteThrough(const std::string& device, std::string_view content, const std::string& named) {
  const int fd = ::open(device.c_str(), O_WRONLY | O_NOCTTY | O_CLOEXEC);
  if (fd < 0) throw OutputError(named, std::string("cannot open for writing: ") + std::strerror(errno));
  if (!WriteAll(fd, content.data(), content.size())) {
    const std::string reason = std::strerror(errno);
    ::close(fd);
    throw OutputError(named, "write failed: " + reason);
  }
  if (::close(fd) != 0) throw OutputError(named, std::string("close failed: ") + std::strerror(errno));
}

void CommitTemporaryFile(const std::string& temp, const OutputFileTarget& target, const std::string& named) {
  if (target.write_through) {
    std::string content;
    {
      std::ifstream in(temp, std::ios::binary);
      std::ostringstream bytes;
      bytes << in.rdbuf();
      content = bytes.str();
      if (!in) {
        std::remove(temp.c_str());
        throw OutputError(named, "cannot read back the temporary file " + temp);
      }
    }
    std::remove(temp.c_str());
    WriteThrough(target.path, content, named);
    return;
  }
  if (::chmod(temp.c_str(), static_cast<mode_t>(OutputFileMode(target.path))) != 0) {
    const std::string reason = std::strerror(errno);
    std::remove(temp.c_str());
    throw OutputError(named, "cannot set permissions: " + reason);
  }
  std::error_code ec;
  fs::rename(temp, target.path, ec);
  if (ec) {
    std::remove(temp.c_str());
    throw OutputError(named, "cannot rename the temporary file: " + ec.message());
  }
}

}  // namespace avdet
