#include "auger/pipeline/discrepancy_report.hpp"

#include <cmath>

#include "auger/calib/model_card.hpp"
#include "auger/core/error.hpp"

namespace auger::pipeline {

using io::Json;
using io::json_number;

DiscrepancyRun run_discrepancy(const std::vector<calib::NamedColumn>& columns, const std::string& source,
                               const std::string& baseline_column, const std::filesystem::path& model_card,
                               const calib::DiscrepancyOptions& options, std::vector<std::string> notes,
                               const std::function<void(const std::string&)>& progress) {
  if (baseline_column.empty() == model_card.empty())
    throw InputError(
        source, baseline_column.empty() ? "no simulation to judge" : "both a baseline column and a model card given",
        "give exactly one: the column holding the simulation's prediction, or a reduced-model card");
  const auto say = [&](const std::string& line) {
    if (progress) progress(line);
  };
  DiscrepancyRun out;
  out.data = calib::make_measured_data(columns, baseline_column, source);
  std::optional<calib::ReducedModelCard> card;
  if (!model_card.empty()) {
    card = calib::read_reduced_model_card(model_card);
    say("discrepancy: reduced-model baseline from card " + model_card.string());
    out.data.baseline_kg_s = calib::reduced_model_baseline(card->parameters, out.data.speed_rpm);
    out.data.baseline_name = "model:" + model_card.filename().string();
  }
  if (!out.data.covariate(calib::time_column)) notes.push_back("no time_s column: Durbin–Watson uses row order");
  if (out.data.std_kg_s.size()) notes.push_back("std_kg_s is used for error bars only; the fits are unweighted");
  say("discrepancy: fitting " + std::to_string(calib::standard_mechanism_names().size()) + " candidates with " +
      calib::to_string(options.freedom) + " freedom");
  out.report = calib::analyse_discrepancy(out.data, options);
  if (card && out.report.verdict == calib::Verdict::explained)
    out.embedded = calib::fit_mechanism_in_reduced_model(out.data, card->parameters, out.report.chosen_candidate(),
                                                         options.freedom);
  out.notes = std::move(notes);
  return out;
}

namespace {

Json estimates_json(const std::vector<calib::ParameterEstimate>& ps) {
  Json a = Json::array();
  for (const auto& p : ps)
    a.push_back({{"name", p.name},
                 {"unit", p.unit},
                 {"estimate", json_number(p.estimate)},
                 {"std_error", json_number(p.std_error)},
                 {"ci95_low", json_number(p.ci_low)},
                 {"ci95_high", json_number(p.ci_high)}});
  return a;
}

Json test_json(const calib::FTestResult& f) {
  return {{"available", f.available},  {"statistic", json_number(f.statistic)}, {"df1", json_number(f.df1)},
          {"df2", json_number(f.df2)}, {"p", json_number(f.p_value)},           {"note", f.note}};
}

Json diagnostics_json(const calib::Diagnostics& d) {
  Json cov = Json::array();
  for (const auto& c : d.covariates)
    cov.push_back({{"name", c.name},
                   {"r", json_number(c.trend.r)},
                   {"slope", json_number(c.trend.slope)},
                   {"p", json_number(c.trend.p_value)}});
  return {{"bias_kg_s", json_number(d.bias)},
          {"bias_p", json_number(d.bias_p)},
          {"speed_trend",
           {{"r", json_number(d.speed_trend.r)},
            {"slope_kg_s_per_rpm", json_number(d.speed_trend.slope)},
            {"p", json_number(d.speed_trend.p_value)}}},
          {"curvature_p", json_number(d.curvature_p)},
          {"runs_test",
           {{"available", d.runs.available},
            {"runs", d.runs.runs},
            {"expected", json_number(d.runs.expected_runs)},
            {"z", json_number(d.runs.z)},
            {"p", json_number(d.runs.p_value)},
            {"order", "rpm"}}},
          {"durbin_watson",
           {{"available", d.durbin_watson.available},
            {"d", json_number(d.durbin_watson.statistic)},
            {"lag1_correlation", json_number(d.durbin_watson.lag1_correlation)},
            {"p", json_number(d.durbin_watson.p_value)},
            {"order", d.durbin_watson_order}}},
          {"lack_of_fit", test_json(d.lack_of_fit)},
          {"breusch_pagan", test_json(d.breusch_pagan)},
          {"levene", test_json(d.levene)},
          {"covariates", cov},
          {"patterns", d.patterns}};
}

Json checks_json(const calib::ResidualChecks& c) {
  Json list = Json::array();
  for (const auto& k : c.checks)
    list.push_back({{"name", k.name},
                    {"available", k.available},
                    {"statistic", json_number(k.statistic)},
                    {"p", json_number(k.p_value)},
                    {"passed", k.passed},
                    {"note", k.note}});
  return {{"all_pass", c.all_pass},
          {"ar1_modelled", c.ar1_modelled},
          {"ar1_rho", json_number(c.ar1_rho)},
          {"family_alpha", json_number(c.family_alpha)},
          {"per_check_alpha", json_number(c.per_check_alpha)},
          {"checks", list}};
}

Json gp_json(const calib::GpDiscrepancy& g) {
  Json levels = Json::array();
  for (const auto& l : g.levels)
    levels.push_back({{"rpm", json_number(l.speed_rpm)},
                      {"baseline_kg_s", json_number(l.baseline_kg_s)},
                      {"correction_kg_s", json_number(l.correction_kg_s)},
                      {"corrected_kg_s", json_number(l.corrected_kg_s)},
                      {"ci95_low", json_number(l.ci95_low)},
                      {"ci95_high", json_number(l.ci95_high)},
                      {"prediction95_low", json_number(l.prediction95_low)},
                      {"prediction95_high", json_number(l.prediction95_high)}});
  const auto& h = g.hyper;
  return {{"available", g.available},
          {"note", g.note},
          {"hyperparameters",
           {{"constant_sd_kg_s", json_number(h.constant_sd_kg_s)},
            {"speed_sd_kg_s", json_number(h.speed_sd_kg_s)},
            {"speed_length_rpm", json_number(h.speed_length_rpm)},
            {"uses_time", h.uses_time},
            {"time_sd_kg_s", json_number(h.time_sd_kg_s)},
            {"time_length_s", json_number(h.time_length_s)},
            {"noise_sd_kg_s", json_number(h.noise_sd_kg_s)}}},
          {"log_marginal_likelihood", json_number(g.log_marginal_likelihood)},
          {"largest_correction_kg_s", json_number(g.largest_correction_kg_s)},
          {"largest_correction_at_rpm", json_number(g.largest_correction_at_rpm)},
          {"time_part_range_kg_s", json_number(g.time_part_range_kg_s)},
          {"loo_rmse", json_number(g.loo_rmse)},
          {"baseline_loo_rmse", json_number(g.baseline_loo_rmse)},
          {"loo_gain_percent", json_number(g.loo_gain_percent)},
          {"levels", levels}};
}

}  // namespace

Json discrepancy_report_json(const calib::DiscrepancyReport& r, const std::vector<std::string>& notes,
                             const calib::EmbeddedMechanismFit* embedded) {
  // Keys of issue 7: selected, candidates [{effect, parameters, rmse, loo_rmse, aicc, delta_aicc, p_value}], base and
  // extended {rmse, loo_rmse}, gain {loo_rmse_reduction_percent}, diagnostics; flows and RMSEs in kg/s.
  Json cands = Json::array();
  for (const auto& c : r.candidates)
    cands.push_back({{"effect", c.name},
                     {"applicable", c.applicable},
                     {"not_applicable_reason", c.not_applicable_reason},
                     {"k", c.k},
                     {"parameters", estimates_json(c.parameters)},
                     {"rss", json_number(c.applicable ? c.rss : NAN)},
                     {"rmse", json_number(c.applicable ? c.rmse : NAN)},
                     {"loo_rmse", json_number(c.applicable ? c.loo_rmse : NAN)},
                     {"aicc", json_number(c.applicable ? c.aicc : NAN)},
                     {"delta_aicc", json_number(c.applicable ? c.delta_aicc : NAN)},
                     {"f", json_number(c.f_test.available ? c.f_test.statistic : NAN)},
                     {"p_value", json_number(c.f_test.available ? c.f_test.p_value : NAN)},
                     {"converged", c.converged},
                     {"implausible", c.implausible},
                     {"passes_threshold", c.passes_threshold},
                     {"unidentified", c.unidentified},
                     {"explains", c.explains},
                     {"family", c.family},
                     {"superseded", c.superseded},
                     {"checks", c.applicable ? checks_json(c.checks) : Json(nullptr)},
                     {"selected", c.chosen},
                     {"reading", c.reading},
                     {"explanation", c.explanation}});
  const auto& ch = r.chosen_candidate();
  Json j{{"source", r.source},
         {"baseline", r.baseline_name},
         {"freedom", calib::to_string(r.freedom)},
         {"n", r.n},
         {"speed_levels", r.speed_levels},
         {"replicates", r.replicates},
         {"loo_scheme", r.loo_scheme},
         {"threshold", r.threshold},
         {"verdict", calib::to_string(r.verdict)},
         {"selected", r.verdict == calib::Verdict::explained ? Json(r.selected) : Json(nullptr)},
         {"selected_member", r.verdict == calib::Verdict::explained ? Json(r.selected_member) : Json(nullptr)},
         {"ambiguous_with", r.ambiguous_with},
         {"separating_measurement",
          r.verdict == calib::Verdict::ambiguous ? Json(r.separating_measurement) : Json(nullptr)},
         {"what_is_wrong", r.verdict == calib::Verdict::unexplained ? Json(r.what_is_wrong) : Json(nullptr)},
         {"nonparametric", r.verdict == calib::Verdict::unexplained ? gp_json(r.gp) : Json(nullptr)},
         {"baseline_checks", checks_json(r.baseline.checks)},
         {"candidates", cands},
         {"base",
          {{"rmse", json_number(r.baseline.rmse)},
           {"loo_rmse", json_number(r.baseline.loo_rmse)},
           {"bias", json_number(r.baseline.bias)},
           {"parameters", estimates_json(r.baseline.parameters)}}},
         {"extended",
          {{"effect", ch.name},
           {"rmse", json_number(ch.rmse)},
           {"loo_rmse", json_number(ch.loo_rmse)},
           {"bias", json_number(ch.bias)},
           {"parameters", estimates_json(ch.parameters)}}},
         {"gain",
          {{"loo_rmse_reduction_percent", json_number(100 * (1 - ch.loo_rmse / r.baseline.loo_rmse))},
           {"loo_rmse_before", json_number(r.baseline.loo_rmse)},
           {"loo_rmse_after", json_number(ch.loo_rmse)}}},
         {"diagnostics", {{"before", diagnostics_json(r.before)}, {"after", diagnostics_json(r.after)}}},
         {"reading", ch.reading},
         {"summary", r.summary},
         {"notes", notes}};
  if (embedded)
    j["model_embedded"] = {{"effect", embedded->mechanism},
                           {"available", embedded->available},
                           {"note", embedded->note},
                           {"rmse", json_number(embedded->available ? embedded->rmse : NAN)},
                           {"loo_rmse", json_number(embedded->available ? embedded->loo_rmse : NAN)},
                           {"aicc", json_number(embedded->available ? embedded->aicc : NAN)},
                           {"parameters", estimates_json(embedded->estimates)}};
  return j;
}

}  // namespace auger::pipeline
