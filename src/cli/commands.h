// The avdet subcommands. Each Add*Command registers its options on `app`
// and a callback that fills the library's Options structs, calls the
// library and prints; no metric or IO logic lives in the CLI.
#pragma once

#include <CLI/CLI.hpp>

namespace avdet::cli {

void AddScoreCommand(CLI::App& app);

}  // namespace avdet::cli
