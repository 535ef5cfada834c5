// The avdet subcommands. Each Add*Command registers its options on `app`
// and a callback that fills the library's Options structs, calls the
// library and prints; no metric or IO logic lives in the CLI.
#pragma once

#include <CLI/CLI.hpp>

namespace avdet::cli {

// Built into the avdet program.
void AddScoreCommand(CLI::App& app);

// In the media module (OpenCV, libsndfile), loaded only for its commands.
void AddSynthCommand(CLI::App& app);
void AddAudioCommands(CLI::App& app);     // heuristic, noise, snr-sweep
void AddBaselineCommands(CLI::App& app);  // baseline, tune
void AddTablesCommands(CLI::App& app);    // tables, reproduce

// The media module's commands, by name.
inline constexpr const char* kMediaCommands[] = {"synth", "heuristic", "noise", "snr-sweep",
                                                 "baseline", "tune", "tables", "reproduce"};

}  // namespace avdet::cli
