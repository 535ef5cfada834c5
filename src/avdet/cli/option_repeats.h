// One rule for every option of every subcommand: nothing is given twice.
//
// CLI11 alone keeps the last of a flag given twice and every entry of a
// list ("--channels 0,0,1", "--set a=1 --set a=2"), so one of two values
// the user gave would be dropped or counted twice without a word.
// RefuseRepeats(app) makes the program refuse, with the option's name:
//   - an option that takes one value, or a flag, given twice (even with the
//     same value);
//   - an entry repeated in a list option (--channels, --only, --classes,
//     --snr, --compare, ...): the same text, or for a number option
//     (CLI11's type INT, UINT, FLOAT, NUMBER) the same number ("0,00");
//   - a list option of NAME=VALUE entries (its type name, as --help shows
//     it, holds a '=': "NAME=VALUE", "SNR=FILE") that names one NAME twice
//     ("--set threshold=10 --set threshold=20", "--row 'AV-Det'=a --row 'AV-Det'=b").
// No list option of avdet means anything by a repeated entry; a new one
// that did would need its own rule here.
//
// The check runs once the command line is read and every value converted
// and validated, before any subcommand's callback runs (the top-level app's
// parse-complete callback), and throws std::invalid_argument, as the jobs'
// own checks of their options do ("--channels: channel 0 is given twice"):
// "avdet: error: --set: ..." and exit status 1.
#pragma once

#include <CLI/CLI.hpp>

#include <cstdlib>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace avdet::cli {

// The number in `text`, if all of it is one.
inline bool RepeatNumber(const std::string& text, double* value) {
  if (text.empty()) return false;
  char* end = nullptr;
  *value = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size();
}

// Whether two entries of `option` say the same thing (see above).
inline bool SameEntry(const CLI::Option& option, const std::string& a, const std::string& b) {
  const std::string type = option.get_type_name();
  if (type.find('=') != std::string::npos) {
    const std::string ka = a.substr(0, a.find('=')), kb = b.substr(0, b.find('='));
    double x = 0, y = 0;
    return ka == kb || (RepeatNumber(ka, &x) && RepeatNumber(kb, &y) && x == y);
  }
  if (a == b) return true;
  if (type == "INT" || type == "UINT" || type == "FLOAT" || type == "NUMBER") {
    double x = 0, y = 0;
    return RepeatNumber(a, &x) && RepeatNumber(b, &y) && x == y;
  }
  return false;
}

// Whether `option` holds one value (or is a flag) rather than a list.
inline bool TakesOneValue(const CLI::Option& option) {
  return option.get_expected_max() <= 1 && option.get_type_size_max() <= 1 && !option.get_allow_extra_args();
}

// What is given twice on the command line `app` has read, in `option`:
// "" when nothing is.
inline std::string OptionRepeat(const CLI::Option& option) {
  const std::vector<std::string>& results = option.results();
  const std::string name = option.get_name(/*positional=*/false, /*all_options=*/false);
  if (TakesOneValue(option)) {
    if (results.size() < 2) return "";
    return name + " is given twice; give it once";
  }
  const bool keyed = option.get_type_name().find('=') != std::string::npos;
  for (size_t i = 1; i < results.size(); ++i) {
    for (size_t j = 0; j < i; ++j) {
      if (!SameEntry(option, results[j], results[i])) continue;
      if (keyed) {
        return name + ": \"" + results[i].substr(0, results[i].find('=')) +
               "\" is given twice (" + results[j] + ", " + results[i] + "); give each name once";
      }
      return name + ": \"" + results[i] + "\" is given twice" +
             (results[i] == results[j] ? std::string() : " (as \"" + results[j] + "\")") + "; give each once";
    }
  }
  return "";
}

// The first repeat in `app` and the subcommands it has read, or "".
inline std::string FirstRepeat(const CLI::App& app) {
  for (const CLI::Option* option : app.get_options()) {
    if (std::string problem = OptionRepeat(*option); !problem.empty()) return problem;
  }
  for (const CLI::App* sub : app.get_subcommands()) {
    if (std::string problem = FirstRepeat(*sub); !problem.empty()) return problem;
  }
  return "";
}

// Every option of `app` and its subcommands, recursively.
inline void EachOption(CLI::App& app, const std::function<void(CLI::Option&)>& visit) {
  for (CLI::Option* option : app.get_options()) visit(*option);
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) EachOption(*sub, visit);
}

// Installs the rule on `app` (the program's top-level app), after every
// subcommand is added: one-value options keep their values for the check
// (CLI11 would otherwise keep the last of a flag, or stop with its own
// message), and the check runs before any callback. `passed` (may be
// empty) runs after the check, when nothing is repeated (the tests stop
// there, before any job).
inline void RefuseRepeats(CLI::App& app, std::function<void()> passed = {}) {
  EachOption(app, [](CLI::Option& option) {
    if (TakesOneValue(option) && option.get_positional() == false) {
      option.multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    }
  });
  app.parse_complete_callback([&app, passed = std::move(passed)] {
    if (const std::string problem = FirstRepeat(app); !problem.empty()) {
      throw std::invalid_argument(problem);
    }
    if (passed) passed();
  });
}

}  // namespace avdet::cli
