// Writing output files so that a reader never sees half of one: the content
// goes to a temporary file beside the target, which is renamed over the
// target once complete. On failure the target is untouched and the
// temporary file removed. The file keeps the mode of a file it replaces
// (without setuid and setgid); a new one gets 0666 less the umask. A
// symbolic link is followed (the file it leads to is replaced, the link
// kept); a device or a FIFO is written through, never replaced; a folder
// or a socket is refused (ResolveOutputFile, output_files.h). The
// temporary is registered for removal on interruption.
#pragma once

#include <string>
#include <string_view>

namespace avdet {

// Throws std::runtime_error naming the path when the file cannot be written.
void WriteFileAtomically(const std::string& path, std::string_view content);

}  // namespace avdet
