// avdet tables: Table I / Table II from an experiment manifest, with
// bootstrap intervals, beside the published figures, and PR curves.
// avdet reproduce: the main job: synthetic dataset, baselines, tables,
// heuristic, SNR sweep, into one folder with an index. The jobs are
// pipelines/tables.h and pipelines/reproduce.h.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>

#include "avdet/cli/commands.h"
#include "avdet/metrics/protocol.h"
#include "avdet/pipelines/reproduce.h"
#include "avdet/pipelines/tables.h"
#include "avdet/report/heuristic_report.h"

namespace avdet::cli {
namespace {

struct TablesArgs {
  TablesJobOptions options;
  std::vector<std::string> pairs;  // A,B
  std::string protocol = "coco";
  std::string intervals = "below";
};

void RunTables(const TablesArgs& a) {
  TablesJobOptions options = a.options;
  options.table.evaluation.protocol = *ProtocolFromName(a.protocol);
  options.latex_intervals = *ValueOf(kIntervalPlacementNames, a.intervals);
  for (const std::string& p : a.pairs) {
    const size_t comma = p.find(',');
    if (comma == std::string::npos) throw std::invalid_argument("--compare expects A,B, got " + p);
    options.table.pairs.emplace_back(p.substr(0, comma), p.substr(comma + 1));
  }
  options.errors = options.errors || !options.static_path.empty();
  const PaperTable table = RunTablesJob(options);
  std::cout << RenderPaperTableMarkdown(table);
  std::printf("wrote %s (table.md, table.tex, table.csv, table.json%s%s)\n", options.out.c_str(),
              options.curves ? ", pr_*.png/svg/tex/csv" : "", options.errors ? ", errors.json, errors.md" : "");
}

ModelStageFn model_stage = nullptr;  // set by the program where the models are built

struct ReproduceArgs {
  ReproduceOptions options;
  std::vector<std::string> rows;  // NAME=FILE
  std::string seeds;              // --seeds N | S1,S2,...
};

void RunReproduceCommand(const ReproduceArgs& a) {
  ReproduceOptions options = a.options;
  if (!a.seeds.empty()) options.model_seeds = ParseModelSeeds(a.seeds, options.seed);
  for (const std::string& spec : a.rows) {
    const size_t eq = spec.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == spec.size()) {
      throw std::invalid_argument("--row expects NAME=FILE, got \"" + spec + "\"");
    }
    options.rows.emplace_back(spec.substr(0, eq), spec.substr(eq + 1));
  }
  const auto start = std::chrono::steady_clock::now();
  ModelStage models;
  if (model_stage) {
    models = [](const ModelStageRequest& request, const std::function<void(const std::string&)>& progress) {
      ModelStageResult result;
      model_stage(&request, &progress, &result);
      return result;
    };
  } else if (options.models) {
    std::fprintf(stderr, "avdet reproduce: the reference models are not built here (libtorch): their rows are "
                         "filled from --row only\n");
  }
  const ReproduceResult r = RunReproduce(
      options,
      [&](const std::string& what) {
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        std::fprintf(stderr, "avdet reproduce [%6.1f s] %s\n", s, what.c_str());
      },
      models);
  std::cout << RenderHeuristicTable(r.heuristic);
  std::printf("wrote %s/heuristic (heuristic.json, per recording .heuristic.csv and .volume.png/.svg)\n",
              options.out.c_str());
  std::cout << RenderSnrSweepTable(r.sweep);
  std::printf("wrote %s/snr (snr_sweep.csv, snr_sweep.json, snr_curve.png/.svg/.tex)\n", options.out.c_str());
  std::cout << "\n" << RenderPaperTableMarkdown(r.table);
  std::cout << "\n" << RenderPaperTableMarkdown(r.students);
  if (r.heuristic.overall) {
    std::printf("\nvolume heuristic precision: Positive %.1f%%, Negative %.1f%% (paper: 94.2%%, 77.7%%)\n",
                100 * r.heuristic.overall->positive.value_or(0), 100 * r.heuristic.overall->negative.value_or(0));
  }
  std::printf("everything is linked from %s\n", r.index.c_str());
}

}  // namespace

void UseModelStage(ModelStageFn stage) { model_stage = stage; }

void AddTablesCommands(CLI::App& app) {
  {
    auto a = std::make_shared<TablesArgs>();
    TablesJobOptions& o = a->options;
    CLI::App* cmd = app.add_subcommand("tables", "the paper's tables from an experiment manifest, with bootstrap intervals");
    cmd->add_option("--manifest", o.manifest, "experiment manifest (JSON, docs/tables.md)")->required();
    cmd->add_option("--out", o.out, "output directory")->required();
    cmd->add_flag("--compare-published", o.table.compare_published, "show the published figure and the difference in each cell");
    cmd->add_option("--published", o.table.published_results, "a published-results.json (default: the paper's, built in)");
    cmd->add_option("--resamples", o.table.bootstrap.resamples, "bootstrap resamples per split")->capture_default_str();
    cmd->add_option("--seed", o.table.bootstrap.seed, "bootstrap seed")->check(Seed())->capture_default_str();
    cmd->add_option("--compare", a->pairs, "A,B: how often row A beats row B over the same resamples");
    cmd->add_option("--protocol", a->protocol, "coco, voc or voc11")->check(CLI::IsMember({"coco", "voc", "voc11"}))->capture_default_str();
    cmd->add_option("--cd-min-score", o.table.evaluation.center_distance.min_score, "CD uses predictions with score >= this")->capture_default_str();
    cmd->add_option("--intervals", a->intervals,
                    "table.tex: each interval below its value (fits a two-column table*), beside it, or none")
        ->check(CLI::IsMember({"below", "beside", "none"}))
        ->capture_default_str();
    cmd->add_flag("--errors", o.errors, "also each row's error breakdown per split (errors.json, errors.md; docs/metrics.md)");
    cmd->add_option("--static", o.static_path,
                    "static vehicles for the breakdown's static type (ground truth keyed as the manifest's; implies --errors)");
    cmd->add_option("--curve-rows", o.curve_rows, "rows drawn in the PR curves, comma separated (default: all)")->delimiter(',');
    cmd->add_option("--threads", o.threads, "worker threads of the manifest's baseline rows")
        ->check(CLI::Range(1, 1024))
        ->capture_default_str();
    cmd->callback([a] { RunTables(*a); });
  }
  {
    auto a = std::make_shared<ReproduceArgs>();
    ReproduceOptions& o = a->options;
    CLI::App* cmd = app.add_subcommand("reproduce", "the main job: synthetic dataset, baselines, reference models, tables, heuristic, SNR curve");
    cmd->add_option("--out", o.out, "output folder")->capture_default_str();
    cmd->add_option("--seed", o.seed, "seed of the dataset and the bootstrap")->check(Seed())->capture_default_str();
    cmd->add_option("--scenes", o.scenes, "scenes of the synthetic dataset")->capture_default_str();
    cmd->add_option("--dynamic", o.dynamic_scenes, "of which handheld")->capture_default_str();
    cmd->add_option("--minutes", o.minutes, "length of each scene in minutes")->capture_default_str();
    cmd->add_option("--row", a->rows,
                    "NAME=FILE: predictions of an AV-Det or student row (Table I's and II's names) on the synthetic "
                    "test split, in place of the reference model's")
        ->type_name("NAME=FILE");
    cmd->add_option("--seeds", a->seeds,
                    "train every model row with N seeds (--seed, --seed + 1, ...) or with the listed seeds S1,S2,... "
                    "and report each as mean, standard deviation, min and max over them (default: --seed alone)");
    cmd->add_flag("--quick", o.quick, "train only the 6-channel teacher and student; one noise seed in the SNR sweep");
    cmd->add_flag("!--no-models", o.models, "train no reference model (their rows from --row only)");
    cmd->add_option("--teacher-epochs", o.epochs.teacher, "epochs of the teachers on the heuristic's pairs")
        ->capture_default_str();
    cmd->add_option("--oracle-epochs", o.epochs.oracle, "epochs of the Oracle teacher")->capture_default_str();
    cmd->add_option("--student-epochs", o.epochs.student, "epochs of the spectrogram students")->capture_default_str();
    cmd->add_option("--quick-student-epochs", o.epochs.quick_student, "epochs of the 6-channel student with --quick")
        ->capture_default_str();
    cmd->add_option("--image-student-epochs", o.epochs.image_student, "epochs of the RGB image student")
        ->capture_default_str();
    cmd->add_option("--threads", o.threads, "threads (0: one per core)")->capture_default_str();
    cmd->add_option("--resamples", o.resamples, "bootstrap resamples")->capture_default_str();
    cmd->callback([a] { RunReproduceCommand(*a); });
  }
}

}  // namespace avdet::cli
