// OutputError: an output that cannot be written (a missing or read-only
// folder, a full disk, a failed rename). Its message names the file (bytes
// outside printable ASCII written as \xNN) and the reason, on one line; the
// CLI prints it and exits 1, as for an InputError.
#pragma once

#include <stdexcept>
#include <string>

#include "avdet/core/error.h"

namespace avdet {

class OutputError : public std::runtime_error {
 public:
  OutputError(const std::string& file, const std::string& what)
      : std::runtime_error(PrintableText(file, kMaxMessagePathBytes) + ": " + PrintableText(what, kMaxMessagePathBytes)), file_(file) {}

  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

}  // namespace avdet
