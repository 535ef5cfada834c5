// The avdet subcommands. Each Add*Command registers its options on `app`
// and a callback that fills the library's Options structs, calls the
// library and prints; no metric or IO logic lives in the CLI.
#pragma once

#include <CLI/CLI.hpp>

#include <charconv>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <system_error>

#include "avdet/io/image_sequence.h"

namespace avdet {
struct ModelStageRequest;
struct ModelStageResult;
}  // namespace avdet

namespace avdet::cli {

// The main job's reference models (pipelines/reproduce_models.h): exported
// by the models module as avdet_reproduce_models and handed by the program
// to the media module (avdet_use_model_stage), whose `reproduce` calls it.
using ModelStageFn = void (*)(const ModelStageRequest* request,
                              const std::function<void(const std::string&)>* progress, ModelStageResult* result);
void UseModelStage(ModelStageFn stage);

// Built into the avdet program.
void AddScoreCommand(CLI::App& app);

// In the media module (OpenCV, libsndfile), loaded only for its commands.
void AddSynthCommand(CLI::App& app);
void AddAudioCommands(CLI::App& app);     // heuristic, noise, snr-sweep, spectrograms
void AddBaselineCommands(CLI::App& app);  // baseline, tune
void AddTablesCommands(CLI::App& app);    // tables, reproduce
void AddDrawCommand(CLI::App& app);       // draw
void AddReportCommand(CLI::App& app);     // report

// In the models module (libtorch), loaded only for its commands.
void AddModelCommands(CLI::App& app);     // train, predict

// A validator for a number option: finite and within [lo, hi] ("nan",
// "inf" and 1e308 are refused with the option's name and the range).
inline CLI::Validator FiniteIn(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        double v = 0;
        try {
          size_t used = 0;
          v = std::stod(text, &used);
          if (used != text.size()) return "expected a number, found \"" + text + "\"";
        } catch (const std::exception&) {
          return "expected a number, found \"" + text + "\"";
        }
        if (!(v >= lo && v <= hi)) {
          return "expected a number from " + CLI::detail::to_string(lo) + " to " + CLI::detail::to_string(hi) +
                 ", found " + text;
        }
        return std::string();
      },
      "FINITE in [" + CLI::detail::to_string(lo) + ", " + CLI::detail::to_string(hi) + "]");
}

// A validator for a seed: a whole number from 0 to 2^64 - 1, in decimal
// ("-1" and 18446744073709551616 are refused, not wrapped or saturated).
inline CLI::Validator Seed() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        uint64_t v = 0;
        const char* end = text.data() + text.size();
        const auto [ptr, ec] = std::from_chars(text.data(), end, v);
        if (text.empty() || ec != std::errc() || ptr != end) {
          return "expected a whole number from 0 to 18446744073709551615, found \"" + text + "\"";
        }
        return std::string();
      },
      "UINT64");
}

// How image times are read: the names' timestamps (their unit), or the
// numbers at a frame rate; an offset.
inline void AddFrameTimeOptions(CLI::App* cmd, FrameTimeOptions* times, std::string* timestamp_unit) {
  cmd->add_option("--timestamp-unit", *timestamp_unit, "unit of the name's timestamp: auto, s, ms, us, ns")
      ->check(CLI::IsMember({"auto", "s", "ms", "us", "ns"}))
      ->capture_default_str();
  cmd->add_option("--fps", times->frame_rate, "image times from the numbers at this frame rate instead of the timestamps")
      ->check(FiniteIn(1e-3, 1e6));
  cmd->add_option("--offset", times->offset_s, "seconds from the recording's start to the first image (or image 0)")
      ->check(FiniteIn(-1e7, 1e7))
      ->capture_default_str();
}

// The media module's commands, by name.
inline constexpr const char* kMediaCommands[] = {"synth",    "heuristic", "noise",  "snr-sweep", "spectrograms",
                                                 "baseline", "tune",      "tables", "reproduce", "draw",
                                                 "report"};
// The models module's commands, by name.
inline constexpr const char* kModelCommands[] = {"train", "predict"};

}  // namespace avdet::cli
