// `auger doe screen` (main effects of a two-level design) and `auger doe path` (steepest ascent/descent).
#include <memory>
#include <sstream>

#include "auger/core/error.hpp"
#include "auger/io/csv.hpp"
#include "auger/pipeline/stats_report.hpp"
#include "auger/stats/screening.hpp"
#include "auger/stats/steepest_path.hpp"
#include "command.hpp"

namespace auger::cli {

namespace {

struct ScreenOptions {
  std::string data, response, factors, dummies;
  std::string error = "dummies";
  int n_pooled = 0;
  double pooling_alpha = 0.05;
  OutputOptions output;
  // path
  std::vector<std::string> levels;
  std::string base;
  double step = 0;
  int steps = 5;
  std::string direction = "ascent";
};

stats::ScreeningResult screen(const ScreenOptions& o) {
  const auto table = io::read_csv(o.data);
  std::vector<std::string> names = split_list(o.factors);
  const auto dummies = split_list(o.dummies);
  if (names.empty()) throw InputError("--factors", "no factors named", "e.g. --factors A,B,C,D,E,F,G");
  std::vector<bool> is_dummy(names.size(), false);
  for (const auto& d : dummies) {
    names.push_back(d);
    is_dummy.push_back(true);
  }
  const Eigen::MatrixXd coded = table.numeric_columns(names);
  const auto y = table.numeric_column(o.response);
  stats::ScreeningOptions opt;
  if (o.error == "dummies") opt.error = dummies.empty() ? stats::ScreeningErrorEstimate::none : stats::ScreeningErrorEstimate::dummy_columns;
  else if (o.error == "pool-smallest") opt.error = stats::ScreeningErrorEstimate::pool_smallest;
  else if (o.error == "pool-nonsignificant") opt.error = stats::ScreeningErrorEstimate::pool_nonsignificant;
  else opt.error = stats::ScreeningErrorEstimate::none;
  opt.n_pooled = o.n_pooled;
  opt.pooling_alpha = o.pooling_alpha;
  return stats::analyse_screening(names, is_dummy, coded,
                                  Eigen::Map<const Eigen::VectorXd>(y.data(), static_cast<Eigen::Index>(y.size())), opt,
                                  o.data);
}

void add_screen_options(CLI::App* cmd, ScreenOptions& o) {
  cmd->add_option("data", o.data, "CSV with coded (-1/0/+1) factor columns and the response")->required()->check(CLI::ExistingFile);
  cmd->add_option("--response", o.response, "response column")->required();
  cmd->add_option("--factors", o.factors, "comma-separated assigned factor columns")->required();
  cmd->add_option("--dummies", o.dummies, "comma-separated unassigned (dummy) columns, the error estimate");
  cmd->add_option("--error", o.error, "error estimate: dummies, pool-smallest, pool-nonsignificant, none")
      ->check(CLI::IsMember({"dummies", "pool-smallest", "pool-nonsignificant", "none"}))->capture_default_str();
  cmd->add_option("--pool", o.n_pooled, "pool-smallest: number of smallest-SS factors pooled into the error")->check(CLI::Range(0, 100));
  cmd->add_option("--pool-alpha", o.pooling_alpha, "pool-nonsignificant: factors with p above this are pooled")->check(CLI::Range(0.0, 1.0));
  add_output_options(cmd, o.output);
}

stats::Factor parse_level(const std::string& spec) {
  const auto r = parse_named_range(spec, "--level", "G:0.1:0.5");
  return {r.name, r.low, r.high, ""};
}

void run_path(const ScreenOptions& o) {
  const auto s = screen(o);
  std::vector<stats::Factor> factors;
  for (const auto& l : o.levels) factors.push_back(parse_level(l));
  if (factors.empty())
    throw InputError("doe path", "no --level given", "name the path's factors with their actual levels, e.g. --level G:0.1:0.5");
  std::vector<std::string> names;
  names.reserve(factors.size());
  for (const auto& f : factors) names.push_back(f.name);
  stats::SteepestPathOptions opt;
  opt.base_factor = o.base.empty() ? names.front() : o.base;
  opt.base_step_actual = o.step;
  opt.n_steps = o.steps;
  opt.direction = o.direction == "descent" ? stats::PathDirection::descent : stats::PathDirection::ascent;
  const auto path = stats::steepest_path(factors, stats::screening_coefficients(s, names), opt);
  std::vector<std::string> header{"step"};
  for (const auto& n : names) header.push_back(n);
  for (const auto& n : names) header.push_back(n + "_coded");
  io::CsvWriter w(header);
  io::Json pts = io::Json::array();
  for (const auto& p : path.points) {
    std::vector<double> row{static_cast<double>(p.step)};
    io::Json jp{{"step", p.step}};
    for (Eigen::Index i = 0; i < p.actual.size(); ++i) {
      row.push_back(p.actual[i]);
      jp["actual"][names[static_cast<std::size_t>(i)]] = p.actual[i];
    }
    for (Eigen::Index i = 0; i < p.coded.size(); ++i) {
      row.push_back(p.coded[i]);
      jp["coded"][names[static_cast<std::size_t>(i)]] = p.coded[i];
    }
    w.row(row);
    pts.push_back(jp);
  }
  io::Json j{{"direction", o.direction}, {"base_factor", opt.base_factor}, {"points", pts}};
  for (Eigen::Index i = 0; i < path.coefficients.size(); ++i) {
    j["coefficients"][names[static_cast<std::size_t>(i)]] = path.coefficients[i];
    j["step_actual"][names[static_cast<std::size_t>(i)]] = path.step_actual[i];
  }
  emit(o.output, w.str(), j);
}

const CommandRegistrar reg(21, [](CLI::App& app) {
  CLI::App* doe = subcommand_group(app, "doe", "Design of experiments: designs, screening analysis, steepest-ascent paths");
  {
    auto o = std::make_shared<ScreenOptions>();
    CLI::App* cmd = doe->add_subcommand("screen", "Main effects, sums of squares, % contribution, ranks and significance of a two-level design");
    add_screen_options(cmd, *o);
    cmd->callback([o] {
      const auto s = screen(*o);
      emit(o->output, pipeline::screening_markdown(s), pipeline::screening_to_json(s));
    });
  }
  {
    auto o = std::make_shared<ScreenOptions>();
    CLI::App* cmd = doe->add_subcommand("path", "Path of steepest ascent/descent from a screening design's first-order coefficients");
    add_screen_options(cmd, *o);
    cmd->add_option("--level", o->levels, "NAME:LOW:HIGH, a path factor with its actual levels at coded -1/+1; repeat")->required();
    cmd->add_option("--base", o->base, "factor whose step is given (default: the first --level)");
    cmd->add_option("--step", o->step, "step of the base factor in actual units")->required();
    cmd->add_option("--steps", o->steps, "number of steps")->check(CLI::Range(1, 1000))->capture_default_str();
    cmd->add_option("--direction", o->direction, "ascent (increase the response) or descent")
        ->check(CLI::IsMember({"ascent", "descent"}))->capture_default_str();
    cmd->callback([o] { run_path(*o); });
  }
});

}  // namespace

}  // namespace auger::cli
