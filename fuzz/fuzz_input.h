// What every fuzz target shares: avdet's readers take paths, so each input
// is written to a file (in a private directory, on /dev/shm when there is
// one) and the reader is run on it. A reader may reject an input only by
// throwing InputError; anything else (a crash, a sanitizer report, another
// exception, a hang, memory beyond libFuzzer's limit) is a finding.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "avdet/core/error.h"

namespace avdet::fuzz {

// The private directory (made on first use, removed at a normal exit).
const std::string& PrivateDirectory();

// Writes the input to <private dir>/<name> and returns that path.
std::string WriteInput(const uint8_t* data, size_t size, const std::string& name);

// Runs `read`; an InputError is an accepted answer to a bad input.
template <class Read>
int Accept(Read&& read) {
  try {
    read();
  } catch (const InputError&) {
  }
  return 0;
}

}  // namespace avdet::fuzz
