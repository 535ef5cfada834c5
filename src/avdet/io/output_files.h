// Output the way a command must write it: whole or not at all, never over
// one of its own inputs, never over what avdet did not write, and nothing
// left behind when the process is interrupted.
//
//   - Files: WriteFileAtomically (atomic_file.h) writes a temporary beside
//     the target and renames it over the target, which must be a regular
//     file or absent (ResolveOutputFile): a symbolic link is followed to
//     the file it leads to (the link is kept), a device or a FIFO is
//     written through in place (never replaced), a folder or a socket is
//     refused.
//   - Folders (OutputFolder): the content is written into a fresh hidden
//     sibling ".<name>.tmp.<pid>.<n>" and renamed into place at Commit,
//     with a marker file (kOutputMarker) that says avdet wrote it. A folder
//     already at the target is replaced only if it is empty or carries the
//     marker (an earlier avdet output); anything else is refused, so a
//     command never deletes what it did not create. The check is made when
//     the folder is created and again at the swap itself: the new folder is
//     renamed without replacing (renameat2 RENAME_NOREPLACE), and where
//     something now stands at the target, it is exchanged (RENAME_EXCHANGE)
//     only if it may be replaced, what was moved aside checked again and
//     swapped back if it is not an empty or an avdet folder (a file system
//     without these flags: moved aside, checked, moved back if foreign).
//     Until Commit, the old folder is untouched; a failure removes the
//     temporary.
//   - Temporary names keep the ".tmp." marker and stay within the file
//     system's limit for a name (NAME_MAX): the target's name in them is
//     shortened where it would not fit (TemporarySiblingName).
//   - Outputs of one run (RefuseOverlappingOutputs): two that are one file
//     (however spelled, through symbolic links, hard links of one file), or
//     one inside an output folder (which is replaced whole), are refused
//     before anything is written.
//   - Inputs: RefuseOutputOverInput fails when an output path is one of
//     the command's inputs (the same file through a symbolic or hard link
//     included), an existing file inside an input directory (every file
//     under a dataset, frames or labels folder is an input), a file
//     inside an input directory of the kind the command reads there, or
//     an existing folder (which the output replaces) that holds an input.
//   - Interruption: temporaries are registered while they exist; after
//     InstallInterruptCleanup (called once by the program, before it
//     starts threads), every signal whose default action ends the process
//     and that is not raised by a fault (SIGINT, SIGTERM, SIGHUP, SIGQUIT,
//     SIGPIPE, SIGUSR1, SIGUSR2, SIGALRM, SIGVTALRM, SIGPROF, SIGIO,
//     SIGXCPU, SIGXFSZ, SIGSTKFLT, SIGPWR, the real-time signals) removes
//     every registered temporary and ends the process with status
//     128 + signal: a write to a closed pipe (`avdet ... | head -1`) stops
//     the run, its temporaries removed. A signal ignored when the program
//     starts (nohup) stays ignored.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace avdet {

// The marker file an avdet output folder holds.
inline constexpr const char* kOutputMarker = ".avdet-output";

// A directory a command reads files of some kinds from.
struct InputDirectory {
  std::string path;
  std::vector<std::string> extensions;  // ".xml", ".png", ... (any case)
};

// Throws InputError naming `output` when it is one of `inputs` or of the
// `directories` (a file, or an existing file inside an input that is a
// directory), a file of one of a directory's extensions inside it, or an
// existing folder that holds one of them. Empty entries are skipped.
void RefuseOutputOverInput(const std::string& output, const std::vector<std::string>& inputs,
                           const std::vector<InputDirectory>& directories = {});

// Throws InputError naming `path` unless it is absent, an empty folder or
// a folder avdet wrote (it holds kOutputMarker): what a command may replace.
// With `command`, a folder that another command wrote (its marker names
// that one) is refused too: for a command that writes into the folder
// rather than replacing it whole.
void RefuseForeignFolder(const std::string& path, const std::string& command = "");

// One output a command writes: the option that names it (for messages),
// its path ("": not written this run), and whether it is a folder (which
// replaces what is at the path whole).
struct NamedOutput {
  std::string option;
  std::string path;
  bool folder = false;
};

// Throws InputError naming the later of two `outputs` that are one file
// (the same path however spelled: "./r.csv" and "r.csv", an absolute path,
// a symbolic link to it, a hard link of it), or that lies inside an output
// folder or is a folder holding one (the folder's swap would delete it).
// Call it with every output a command writes, before writing any.
void RefuseOverlappingOutputs(const std::vector<NamedOutput>& outputs);

// A hidden name for a temporary beside `name` in the folder `dir`:
// "." + name + suffix (suffix holds ".tmp." and what makes it unique), the
// name cut (at a UTF-8 character's start) so that the whole, with
// `reserve` bytes more, fits the file system's limit for a name there
// (pathconf _PC_NAME_MAX; 255 where it says none).
std::string TemporarySiblingName(const std::string& dir, const std::string& name, const std::string& suffix,
                                 size_t reserve = 0);

class OutputFolder {
 public:
  // Checks `path` (absent, an empty folder, or a folder avdet wrote) and
  // creates the temporary folder; `command` is recorded in the marker.
  // Throws InputError naming `path` otherwise.
  OutputFolder(std::string path, std::string command);
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  // The final path, and the temporary folder to write into until Commit.
  const std::string& path() const { return path_; }
  const std::string& work() const { return work_; }

  // Writes the marker and renames the temporary folder into place
  // (replacing an empty folder or an earlier avdet folder there, checked
  // at the swap). Throws InputError naming path() when something else
  // stands there by then; it is kept as it was.
  void Commit();

 private:
  std::string path_;
  std::string command_;
  std::string work_;
  bool committed_ = false;
};

// The temporaries removed on interruption; files or folders.
void RegisterTemporary(const std::string& path);
void UnregisterTemporary(const std::string& path);

// The program and a command module it loads each hold a copy of this
// library: the module's copy forwards its temporaries to the program's
// registry once given the program's hooks.
struct TemporaryRegistryHooks {
  void (*add)(const std::string&) = nullptr;
  void (*remove)(const std::string&) = nullptr;
};
TemporaryRegistryHooks ThisTemporaryRegistry();
void UseTemporaryRegistry(const TemporaryRegistryHooks& hooks);

// Blocks the signals that end the process (above) in the calling thread
// (and so in every thread it starts later) and starts a thread that waits
// for them: it removes the registered temporaries and ends the process.
// SIGPIPE and SIGXFSZ, raised in the thread whose write failed, are
// caught there and passed to that thread. Call once, from the main
// thread, before any other thread starts.
void InstallInterruptCleanup();

// The mode a file written to `target` gets: the mode of the file it
// replaces without its setuid and setgid bits, else 0666 less the
// process's umask.
unsigned OutputFileMode(const std::string& target);

// Where a file written to `path` goes: `path` itself, or the file its
// symbolic links lead to (followed, up to 40 links; the last may name a
// file still to be created); a character or block device or a FIFO there
// is written through in place, never renamed over. Throws OutputError
// naming `path` for a folder, a socket, or a loop of links.
struct OutputFileTarget {
  std::string path;            // the file to write
  bool write_through = false;  // a device or a FIFO: opened and written, not replaced
  // A fresh name for a temporary file that becomes this target: beside
  // it, or for a target written through, in the system's temporary
  // folder.
  std::string TemporaryName() const;
};
OutputFileTarget ResolveOutputFile(const std::string& path);

// Puts the complete temporary file `temp` (named by target.TemporaryName())
// in place: renamed over target.path with OutputFileMode, or copied into
// a target written through and removed. On failure `temp` is removed and
// OutputError names `named` (the path the user gave).
void CommitTemporaryFile(const std::string& temp, const OutputFileTarget& target, const std::string& named);

// Opens the device or FIFO `device` (no create, no truncate), writes
// `content` and closes it; OutputError names `named` on failure.
void WriteThrough(const std::string& device, std::string_view content, const std::string& named);

}  // namespace avdet
