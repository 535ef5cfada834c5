// Compares a pass of the benchmarks with the committed figures and prints
// one table: each benchmark's median real time then and now, the ratio, and
// the ratio against the pass's own (its median ratio, when above 1: a loaded
// machine slows every figure alike). Figures beyond --threshold against the
// pass are marked, counted and repeated at the end, and so is a pass slower
// than the threshold as a whole, so that a slowdown cannot be missed. Timing
// never fails the run (machines are shared and noisy): the exit status is 1
// only for unreadable input.
// Then the peers (bench/peers.json): figures measured on the same input by
// another tool, as ratios.
//
// --current may be given more than once (a pass, then a recheck of what it
// found slower): a figure measured in several passes counts at its fastest,
// since noise on a shared machine only ever adds time.
//
//   compare_benchmarks --committed results/bench --current build/bench-quick
//                      [--current DIR ...] [--threshold 1.5]
//                      [--peers bench/peers.json] [--out F] [--slower-list F]
#include <CLI/CLI.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

double ToSeconds(double value, const std::string& unit) {
  if (unit == "ns") return value * 1e-9;
  if (unit == "us") return value * 1e-6;
  if (unit == "ms") return value * 1e-3;
  return value;
}

// "<program>/<run name>" -> median real time in seconds, from every Google
// Benchmark JSON file in `dir` (the median aggregate when there are
// repetitions, else the single run).
std::map<std::string, double> ReadFigures(const fs::path& dir, std::vector<std::string>* order) {
  std::map<std::string, double> figures;
  if (!fs::is_directory(dir)) return figures;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() == ".json") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  for (const fs::path& file : files) {
    std::ifstream in(file);
    Json doc;
    try {
      doc = Json::parse(in);
    } catch (const Json::exception& e) {
      throw std::runtime_error(file.string() + ": not JSON: " + e.what());
    }
    if (!doc.is_object() || !doc.contains("benchmarks")) continue;  // not Google Benchmark output
    const std::string program = file.stem().string();
    std::map<std::string, double> single;
    for (const Json& b : doc["benchmarks"]) {
      if (!b.contains("real_time") || !b["real_time"].is_number()) continue;  // skipped with an error
      const std::string name = program + "/" + b.value("run_name", b.value("name", ""));
      const double seconds = ToSeconds(b["real_time"].get<double>(), b.value("time_unit", "ns"));
      if (b.value("run_type", "iteration") == "aggregate") {
        if (b.value("aggregate_name", "") != "median") continue;
        if (!figures.count(name) && order) order->push_back(name);
        figures[name] = seconds;
      } else if (!single.count(name)) {
        single[name] = seconds;
        if (!figures.count(name) && order) order->push_back(name);
      }
    }
    for (const auto& [name, seconds] : single) figures.emplace(name, seconds);
  }
  return figures;
}

std::string Human(double seconds) {
  char buf[32];
  if (seconds >= 1) std::snprintf(buf, sizeof buf, "%.2f s", seconds);
  else if (seconds >= 1e-3) std::snprintf(buf, sizeof buf, "%.2f ms", seconds * 1e3);
  else if (seconds >= 1e-6) std::snprintf(buf, sizeof buf, "%.2f us", seconds * 1e6);
  else std::snprintf(buf, sizeof buf, "%.1f ns", seconds * 1e9);
  return buf;
}

std::string Fixed(double value, int digits) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", digits, value);
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"compare a benchmark pass with the committed figures"};
  std::string committed_dir, peers_file, out_file, slower_file;
  std::vector<std::string> current_dirs;
  double threshold = 1.5;
  app.add_option("--committed", committed_dir, "directory of the committed Google Benchmark JSON")->required();
  app.add_option("--current", current_dirs,
                 "directory of this pass's Google Benchmark JSON; more than one: each figure at its fastest")
      ->required();
  app.add_option("--threshold", threshold, "a ratio now/committed above this is reported as a slowdown")
      ->check(CLI::Range(1.0, 100.0));
  app.add_option("--peers", peers_file, "peer figures (bench/peers.json)");
  app.add_option("--out", out_file, "also write the comparison as JSON");
  app.add_option("--slower-list", slower_file, "also write the names of the slower figures, one per line");
  CLI11_PARSE(app, argc, argv);

  try {
    std::vector<std::string> order;
    std::map<std::string, double> now;
    std::map<std::string, int> passes;  // how many passes measured each figure
    std::string current_text;
    for (const std::string& dir : current_dirs) {
      std::vector<std::string> file_order;
      const auto figures = ReadFigures(dir, &file_order);
      if (figures.empty()) throw std::runtime_error(dir + ": no Google Benchmark JSON");
      for (const std::string& name : file_order) {
        const auto [it, inserted] = now.emplace(name, figures.at(name));
        if (inserted) order.push_back(name);
        else it->second = std::min(it->second, figures.at(name));
        ++passes[name];
      }
      current_text += (current_text.empty() ? "" : " + ") + dir;
    }
    const auto then = ReadFigures(committed_dir, nullptr);
    Json report = {{"threshold", threshold}, {"benchmarks", Json::array()}, {"peers", Json::array()}};
    std::printf("Benchmarks: this pass (%s) against the committed figures (%s), median real time%s\n",
                current_text.c_str(), committed_dir.c_str(),
                current_dirs.size() > 1 ? "; a figure marked * was rechecked and counts at its fastest" : "");
    // The pass's own speed: the median ratio over the figures it shares with
    // the committed ones. A loaded machine slows every figure about alike; a
    // regression slows some. Each figure is judged against the pass (its
    // ratio over the pass's, when the pass is the slower), and the pass as a
    // whole against the threshold too, so that neither kind of slowdown goes
    // unreported.
    std::map<std::string, double> ratio_of;  // now / committed, for the figures in both
    for (const std::string& name : order) {
      if (const auto it = then.find(name); it != then.end()) ratio_of[name] = now.at(name) / it->second;
    }
    constexpr size_t kMinFiguresForPassRatio = 8;
    const bool has_pass_ratio = ratio_of.size() >= kMinFiguresForPassRatio;
    double pass_ratio = 1;
    if (has_pass_ratio) {
      std::vector<double> ratios;
      for (const auto& [name, ratio] : ratio_of) ratios.push_back(ratio);
      std::sort(ratios.begin(), ratios.end());
      const size_t m = ratios.size() / 2;
      pass_ratio = ratios.size() % 2 ? ratios[m] : (ratios[m - 1] + ratios[m]) / 2;
    }
    const double machine = std::max(1.0, pass_ratio);
    std::printf("%-72s %12s %12s %8s %8s\n", "benchmark", "committed", "now", "ratio", "vs pass");
    std::vector<std::string> slower;
    for (const std::string& name : order) {
      const double t = now.at(name);
      const auto it = then.find(name);
      Json entry = {{"name", name}, {"now_s", t}, {"passes", passes.at(name)}};
      const std::string shown = passes.at(name) > 1 ? "* " + name : name;
      if (it == then.end()) {
        std::printf("%-72s %12s %12s %8s\n", shown.c_str(), "-", Human(t).c_str(), "new");
      } else {
        const double ratio = ratio_of.at(name);
        const double relative = ratio / machine;
        const char* mark = relative > threshold ? "  <<< SLOWER" : ratio < 1 / threshold ? "  (faster)" : "";
        std::printf("%-72s %12s %12s %7.2fx %7.2fx%s\n", shown.c_str(), Human(it->second).c_str(), Human(t).c_str(),
                    ratio, relative, mark);
        if (relative > threshold) slower.push_back(name);
        entry["committed_s"] = it->second;
        entry["ratio"] = ratio;
        entry["ratio_vs_pass"] = relative;
      }
      report["benchmarks"].push_back(entry);
    }
    report["pass_ratio"] = pass_ratio;

    if (!peers_file.empty()) {
      std::ifstream in(peers_file);
      if (!in) throw std::runtime_error(peers_file + ": cannot open");
      const Json peers = Json::parse(in);
      std::printf("\nPeers, on the same input:\n");
      for (const Json& p : peers.at("peers")) {
        const std::string ours = p.at("ours").get<std::string>();
        const auto o = now.find(ours);
        if (o == now.end()) continue;  // not in this pass
        double peer_s = 0;
        std::string peer_text;
        if (p.contains("peer_seconds")) {
          peer_s = p["peer_seconds"].get<double>();
          peer_text = p.value("peer_name", "peer") + " " + Human(peer_s) + " (recorded)";
        } else {
          const auto q = now.find(p.at("peer").get<std::string>());
          if (q == now.end()) continue;
          peer_s = q->second;
          peer_text = p.value("peer_name", "peer") + " " + Human(peer_s);
        }
        const double ratio = o->second / peer_s;  // avdet's time in units of the peer's
        std::string verdict = ratio <= 1 ? "avdet " + Fixed(1 / ratio, 1) + "x faster" : "avdet " + Fixed(ratio, 2) + "x the peer's time";
        if (p.contains("target_ratio")) {
          const double target = p["target_ratio"].get<double>();
          verdict += ratio <= target ? " (target: within " + Fixed(target, 2) + "x, met)"
                                     : " <<< target: within " + Fixed(target, 2) + "x, NOT MET";
        }
        std::printf("  %s\n      avdet %s; %s: %s\n", p.value("what", ours).c_str(), Human(o->second).c_str(),
                    peer_text.c_str(), verdict.c_str());
        report["peers"].push_back({{"what", p.value("what", ours)}, {"avdet_s", o->second}, {"peer_s", peer_s},
                                   {"avdet_over_peer", ratio}});
      }
    }

    std::printf("\n%zu figures compared with the committed ones; threshold %.2fx.\n", ratio_of.size(), threshold);
    if (has_pass_ratio) {
      std::printf("The pass as a whole (median ratio) ran at %.2fx the committed times%s.\n", pass_ratio,
                  pass_ratio > 1 ? "; \"vs pass\" divides each ratio by it" : "");
    } else {
      std::printf("Too few figures (%zu) to measure the pass as a whole; \"vs pass\" is the plain ratio.\n",
                  ratio_of.size());
    }
    const bool pass_slower = pass_ratio > threshold;
    if (pass_slower) {
      std::printf("\n!!! The whole pass ran %.2fx slower than committed: a loaded machine, or a slowdown of\n"
                  "!!! everything (build type, compiler flags, a shared code path). Rerun on a quiet machine.\n",
                  pass_ratio);
    }
    if (!slower.empty()) {
      std::printf("\n!!! %zu figure(s) slower than committed by more than %.2fx%s:\n", slower.size(), threshold,
                  machine > 1 ? ", beyond the pass's own slowness" : "");
      for (const std::string& s : slower) {
        std::printf("!!!   %s (%.2fx; %.2fx vs pass)\n", s.c_str(), ratio_of.at(s), ratio_of.at(s) / machine);
      }
      std::printf("!!! Shared machines are noisy: %s\n",
                  current_dirs.size() > 1 ? "these stayed slow when rechecked; confirm on a quiet machine before acting."
                                          : "rerun scripts/bench.sh --quick to confirm before acting.");
    } else if (!pass_slower) {
      std::printf("No figure is slower than committed by more than %.2fx.\n", threshold);
    }
    report["slower"] = slower;
    if (!out_file.empty()) std::ofstream(out_file) << report.dump(1) << "\n";
    if (!slower_file.empty()) {
      std::ofstream list(slower_file);
      for (const std::string& s : slower) list << s << "\n";
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "compare_benchmarks: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
