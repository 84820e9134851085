// `auger campaign run`: a live calibration campaign (the reference study's method with model evaluations).
#include <atomic>
#include <cstdlib>
#include <iostream>
#include <unistd.h>
#include <memory>
#include <sstream>
#include <thread>

#include "auger/io/json.hpp"
#include "auger/pipeline/campaign.hpp"
#include "auger/pipeline/campaign_compare.hpp"
#include "auger/pipeline/mpi_executor.hpp"
#include "auger/pipeline/stats_report.hpp"
#include "command.hpp"

namespace auger::cli {

namespace {

/// Test hook (see AUGER_FAULT_EXIT_RANK below): exits the process abruptly at a chosen evaluation, as a crashed
/// rank would.
class ExitingEvaluator : public pipeline::Evaluator {
 public:
  ExitingEvaluator(pipeline::Evaluator& inner, long after) : inner_(inner), after_(after) {}
  std::string backend() const override { return inner_.backend(); }
  std::string version() const override { return inner_.version(); }
  bool thread_safe() const override { return inner_.thread_safe(); }
  pipeline::EvaluationResult evaluate(const pipeline::EvaluationInput& input) override {
    if (calls_++ >= after_) {
      std::cerr << "auger: fault injection: exiting at evaluation " << calls_ << " (AUGER_FAULT_EXIT_RANK)" << std::endl;
      std::_Exit(9);
    }
    return inner_.evaluate(input);
  }

 private:
  pipeline::Evaluator& inner_;
  long after_;
  std::atomic<long> calls_{0};
};

struct CompareCliOptions {
  std::string truth, model;
  std::string out = "campaign-compare";
  bool no_charts = false;
  OutputOptions output;
};

struct CampaignCliOptions {
  std::string card;
  std::string out = "campaign-report";
  std::string cache;
  int jobs = 1;
  bool no_charts = false;
  OutputOptions output;
};

const CommandRegistrar reg(12, [](CLI::App& app) {
  CLI::App* grp = subcommand_group(app, "campaign", "Live calibration campaigns: screening, steepest path, response surface, verification, speed sweep");
  auto o = std::make_shared<CampaignCliOptions>();
  CLI::App* cmd = grp->add_subcommand(
      "run", "Run a campaign card (models/campaigns/*.toml) into a report directory; finished runs are cached, so an "
             "interrupted campaign started again continues where it stopped");
  cmd->add_option("card", o->card, "campaign card (default: the built-in analytic demonstration card)")->check(CLI::ExistingFile);
  cmd->add_option("--out", o->out, "report directory (created if missing; files in it are replaced)")->capture_default_str();
  cmd->add_option("--cache", o->cache, "run cache directory, may be shared between campaigns (default: OUT/cache)");
  cmd->add_option("--jobs", o->jobs, "design points evaluated at the same time (each evaluation may use several threads)")
      ->check(CLI::Range(1, 1024))->capture_default_str();
  cmd->add_flag("--no-charts", o->no_charts, "write tables only, no PNG charts");
  cmd->add_option("--format", o->output.format, "what is printed on standard output at the end")
      ->check(CLI::IsMember({"text", "json"}))->capture_default_str();
  cmd->footer("Under mpirun (e.g. `mpirun -np 4 auger campaign run CARD --out DIR`) the design points of every stage are "
              "spread over the ranks (point i on rank i mod size), the results gathered on every rank, and rank 0 writes "
              "the report: the same tables as a local run. A job that lost a rank is resumed by starting it again (finished "
              "runs are in the cache; the progress lines list the points still missing).");
  cmd->callback([o] {
    pipeline::CampaignOptions opt;
    const std::filesystem::path card_path = o->card.empty() ? pipeline::builtin_campaign_card() : std::filesystem::path(o->card);
    const auto card = pipeline::load_campaign_card(card_path);
    std::unique_ptr<pipeline::MpiSession> mpi;
    if (pipeline::launched_under_mpi()) mpi = std::make_unique<pipeline::MpiSession>();
    const int rank = mpi ? mpi->rank() : 0;
    std::filesystem::path scratch;
    opt.out_dir = o->out;
    opt.cache_dir = o->cache.empty() ? std::filesystem::path(o->out) / "cache" : std::filesystem::path(o->cache);
    if (rank > 0) {  // other ranks analyse too (they need the next design) but write their report copy to scratch
      scratch = std::filesystem::temp_directory_path() / ("auger-campaign-rank" + std::to_string(rank) + "-" + std::to_string(::getpid()));
      opt.out_dir = scratch;
    }
    opt.jobs = o->jobs;
    opt.charts = !o->no_charts && rank == 0;
    opt.distribution = mpi.get();
    const std::string prefix = mpi ? "[rank " + std::to_string(rank) + "/" + std::to_string(mpi->size()) + "] " : "";
    opt.progress = [prefix](const std::string& s) { progress(prefix + s); };
    PrefixedProgressSink rank_stages(&progress_sink(), prefix.empty() ? "" : prefix.substr(0, prefix.size() - 1));
    opt.progress_sink = mpi ? static_cast<ProgressSink*>(&rank_stages) : &progress_sink();
    auto evaluator = pipeline::make_evaluator(card);
    std::unique_ptr<pipeline::Evaluator> killer;
    // Fault injection for the resume test: AUGER_FAULT_EXIT_RANK=R AUGER_FAULT_EXIT_AFTER=N makes rank R exit
    // (status 9, no clean-up) when it starts its (N+1)-th evaluation.
    if (const char* fr = std::getenv("AUGER_FAULT_EXIT_RANK"); fr && std::atoi(fr) == rank) {
      const char* fa = std::getenv("AUGER_FAULT_EXIT_AFTER");
      killer = std::make_unique<ExitingEvaluator>(*evaluator, fa ? std::atol(fa) : 0);
    }
    pipeline::CampaignOutcome r;
    try {
      r = pipeline::run_campaign(card, killer ? *killer : *evaluator, opt);
    } catch (...) {
      if (!scratch.empty()) std::filesystem::remove_all(scratch);
      throw;
    }
    if (!scratch.empty()) std::filesystem::remove_all(scratch);
    if (rank > 0) return;
    io::Json j;
    j["report"] = (std::filesystem::path(o->out) / "summary.md").string();
    j["selected"] = r.selected;
    io::Json optimum;
    for (std::size_t i = 0; i < r.rs_factors.size(); ++i) optimum[r.rs_factors[i].name] = io::json_number(r.optimum.actual(static_cast<Eigen::Index>(i)));
    j["optimum"] = optimum;
    j["predicted_kg_s"] = io::json_number(r.optimum.prediction.value);
    j["pi_kg_s"] = {io::json_number(r.optimum.prediction.pi_low), io::json_number(r.optimum.prediction.pi_high)};
    j["verification_mean_kg_s"] = io::json_number(r.verification_mean_kg_s);
    j["verification_error_percent"] = io::json_number(r.verification_error_percent);
    j["verification_within_pi"] = r.verification_within_pi;
    j["failed_points"] = r.failed.size();
    j["runs"] = {{"runs", r.runner.runs}, {"evaluations", r.runner.evaluations}, {"cache_hits", r.runner.cache_hits},
                 {"retries", r.runner.retries}, {"failed", r.runner.failed}};
    j["files"] = r.files;
    std::ostringstream t;
    t << "Report: " << j["report"].get<std::string>() << " (" << r.files.size() << " files)\nSelected factors:";
    for (const auto& s : r.selected) t << " " << s;
    t << "\nOptimum:";
    for (std::size_t i = 0; i < r.rs_factors.size(); ++i)
      t << " " << r.rs_factors[i].name << " = " << pipeline::fmt(r.optimum.actual(static_cast<Eigen::Index>(i)), 5);
    t << "\nPredicted " << pipeline::fmt(r.optimum.prediction.value, 5) << " kg/s (PI " << pipeline::fmt(r.optimum.prediction.pi_low, 5)
      << " .. " << pipeline::fmt(r.optimum.prediction.pi_high, 5) << "); verification " << pipeline::fmt(r.verification_mean_kg_s, 5)
      << " kg/s, error " << pipeline::fmt(r.verification_error_percent, 3) << " %\nRuns: " << r.runner.runs << " (" << r.runner.evaluations
      << " evaluations, " << r.runner.cache_hits << " cached, " << r.failed.size() << " failed points)\n";
    emit(o->output, t.str(), j);
  });

  auto c = std::make_shared<CompareCliOptions>();
  CLI::App* cmp = grp->add_subcommand(
      "compare", "Compare two campaigns of the same card run on two backends (truth, normally the DEM, against a model, normally the "
                 "reduced model): the same significant factors? the model optimum inside the truth surface's prediction interval? "
                 "the model's error at every truth point");
  cmp->add_option("truth", c->truth, "report directory of the truth campaign (holds campaign.json)")->required()->check(CLI::ExistingDirectory);
  cmp->add_option("model", c->model, "report directory of the model campaign (its card rebuilds the model evaluator)")
      ->required()->check(CLI::ExistingDirectory);
  cmp->add_option("--out", c->out, "report directory (created if missing; files in it are replaced)")->capture_default_str();
  cmp->add_flag("--no-charts", c->no_charts, "write tables only, no PNG charts");
  cmp->add_option("--format", c->output.format, "what is printed on standard output at the end")
      ->check(CLI::IsMember({"text", "json"}))->capture_default_str();
  cmp->footer("Example: `auger study --backend dem --out study-dem` and `auger study --out study-reduced`, then "
              "`auger campaign compare study-dem/campaign study-reduced/campaign --out compare`. Writes compare.md, compare.json, "
              "compare_points.csv, compare_parity.png and compare_errors.png.");
  cmp->callback([c] {
    pipeline::CampaignCompareOptions opt;
    opt.out_dir = c->out;
    opt.charts = !c->no_charts;
    opt.progress = [](const std::string& s) { progress(s); };
    const auto r = pipeline::compare_campaigns(c->truth, c->model, opt);
    io::Json j;
    j["report"] = (std::filesystem::path(c->out) / "compare.md").string();
    j["same_selected"] = r.same_selected;
    j["target_inside_pi"] = r.cross_check_available ? io::Json(r.target_inside_pi) : io::Json(nullptr);
    const auto& all = r.errors.back();
    j["rms_error_percent"] = io::json_number(all.rms_percent);
    j["max_abs_error_percent"] = io::json_number(all.max_abs_percent);
    j["points"] = all.points;
    j["findings"] = r.findings;
    j["files"] = r.files;
    std::ostringstream t;
    t << "Report: " << j["report"].get<std::string>() << " (" << r.files.size() << " files)\n";
    for (const auto& f : r.findings) t << "- " << f << "\n";
    for (const auto& n : r.notes) t << "NOTE: " << n << "\n";
    emit(c->output, t.str(), j);
  });
});

}  // namespace

}  // namespace auger::cli
