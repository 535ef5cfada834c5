// Writing output files so that a reader never sees half of one: the content
// goes to a temporary file beside the target, which is renamed over the
// target once complete. On failure the target is untouched and the
// temporary file removed. The file keeps the mode of a file it replaces;
// a new one gets 0666 less the umask. The temporary is registered for
// removal on interruption (output_files.h).
#pragma once

#include <string>
#include <string_view>

namespace avdet {

// Throws std::runtime_error naming the path when the file cannot be written.
void WriteFileAtomically(const std::string& path, std::string_view content);

}  // namespace avdet
