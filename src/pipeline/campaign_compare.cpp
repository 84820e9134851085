// `auger campaign compare`: a truth campaign (DEM) against a model campaign (reduced model) of the same card —
// significant factors, optimum within the truth's prediction interval, the model's error at every truth point.
// Prediction interval: Montgomery, Design and Analysis of Experiments, 8th ed., §10.6.
#include "auger/pipeline/campaign_compare.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "auger/core/error.hpp"
#include "auger/io/atomic_file.hpp"
#include "auger/io/chart.hpp"
#include "auger/io/csv.hpp"
#include "auger/io/json.hpp"
#include "auger/pipeline/campaign.hpp"
#include "auger/pipeline/stats_report.hpp"
#include "auger/stats/regression.hpp"
#include "auger/stats/terms.hpp"

namespace auger::pipeline {

namespace fs = std::filesystem;
using io::Json;
using io::json_number;

namespace {

constexpr const char* where_compare = "campaign compare";

double number_or_nan(const Json& j) { return j.is_number() ? j.get<double>() : std::nan(""); }

/// campaign.json of a report directory, with the keys the comparison needs.
struct CampaignRecord {
  fs::path dir;
  Json j;
  std::string backend, version, card;
  std::vector<std::string> selected;
  std::map<std::string, double> calibrated;
  double target_kg_s, target_rpm;
  std::string stopped;  ///< "stopped at the <stage> stage: <reason>" (empty: the campaign finished)
};

CampaignRecord read_campaign(const fs::path& dir, const std::string& role) {
  const fs::path file = dir / "campaign.json";
  if (!fs::exists(file))
    throw InputError(where_compare, "the " + role + " directory '" + dir.string() + "' has no campaign.json",
                     "pass a campaign report directory (the --out of `auger campaign run`, or the campaign/ folder of an `auger study` report)");
  Json j;
  try {
    j = Json::parse(io::read_file(file));
  } catch (const Json::exception& e) {
    throw InputError(file.string(), std::string("not valid JSON: ") + e.what(), "run the campaign again to rewrite it");
  }
  const char* needed[] = {"case", "target", "points"};
  for (const char* k : needed)
    if (!j.contains(k))
      throw InputError(file.string(), std::string("has no '") + k + "' entry (written by an older auger, or a campaign that stopped early)",
                       "run the campaign again with this auger: finished runs come from its cache, only the analysis is redone");
  try {
    std::map<std::string, double> calibrated;  // absent when the campaign stopped before its optimum
    if (j.contains("calibrated"))
      for (const auto& [k, v] : j.at("calibrated").items()) calibrated[k] = v.get<double>();
    std::string stopped;
    if (j.contains("stopped"))
      stopped = "stopped at the " + j.at("stopped").at("stage").get<std::string>() + " stage: " + j.at("stopped").at("reason").get<std::string>();
    return CampaignRecord{dir,
                          j,
                          j.at("case").at("backend").get<std::string>(),
                          j.at("case").at("evaluator_version").get<std::string>(),
                          j.value("card", std::string()),
                          j.contains("screening") ? j.at("screening").at("selected").get<std::vector<std::string>>()
                                                  : std::vector<std::string>{},
                          std::move(calibrated),
                          j.at("target").at("mass_flow_kg_s").get<double>(),
                          j.at("target").at("speed_rpm").get<double>(),
                          std::move(stopped)};
  } catch (const Json::exception& e) {
    throw InputError(file.string(), std::string("unexpected layout: ") + e.what(), "run the campaign again to rewrite it");
  }
}

/// The screened factors (empty when the campaign stopped before its screening analysis).
std::vector<std::string> factor_names_of(const CampaignRecord& r) {
  std::vector<std::string> n;
  if (r.j.contains("screening"))
    for (const auto& t : r.j.at("screening").at("effects")) n.push_back(t.at("factor").get<std::string>());
  return n;
}

/// The truth campaign's reduced response-surface model refitted from its recorded design points.
struct TruthSurface {
  stats::RegressionFit fit;
  double max_coefficient_rel_diff = 0;  ///< against the recorded fit (self-check)
};

std::optional<TruthSurface> refit_truth_surface(const CampaignRecord& r, std::string& reason) {
  if (!r.j.contains("response_surface")) {
    reason = "the truth campaign has no response surface";
    return std::nullopt;
  }
  const Json& rf = r.j.at("response_surface").at("reduced");
  const auto names = rf.at("factors").get<std::vector<std::string>>();
  std::string spec;
  for (const auto& t : rf.at("terms")) spec += (spec.empty() ? "" : ", ") + t.get<std::string>();
  stats::RegressionData data;
  data.factor_names = names;
  data.response_name = "mass_flow_kg_s";
  for (const auto& c : rf.at("coding")) data.coding.push_back({c.at("low").get<double>(), c.at("high").get<double>()});
  std::vector<std::vector<double>> rows;
  std::vector<double> y;
  for (const auto& p : r.j.at("points")) {
    if (p.at("stage") != "response_surface" || !p.at("ok").get<bool>()) continue;
    std::vector<double> row;
    for (const auto& n : names) row.push_back(p.at("parameters").at(n).get<double>());
    rows.push_back(row);
    y.push_back(p.at("mass_flow_kg_s").get<double>());
  }
  data.actual.resize(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(names.size()));
  data.response.resize(static_cast<Eigen::Index>(rows.size()));
  for (std::size_t i = 0; i < rows.size(); ++i) {
    for (std::size_t k = 0; k < names.size(); ++k) data.actual(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k)) = rows[i][k];
    data.response(static_cast<Eigen::Index>(i)) = y[i];
  }
  TruthSurface s;
  try {
    s.fit = stats::fit_regression(data, stats::parse_model(spec, names));
  } catch (const Error& e) {
    reason = std::string("the truth surface could not be refitted from its design points: ") + e.what();
    return std::nullopt;
  }
  const auto& coefs = rf.at("coefficients");
  for (std::size_t i = 0; i < coefs.size() && i < s.fit.coefficients.size(); ++i) {
    const double recorded = coefs[i].at("estimate").get<double>();
    const double scale = std::max(std::abs(recorded), 1e-12 * std::max(1.0, std::abs(s.fit.beta(0))));
    s.max_coefficient_rel_diff = std::max(s.max_coefficient_rel_diff, std::abs(s.fit.coefficients[i].estimate - recorded) / scale);
  }
  return s;
}

ErrorSummary summarise(const std::string& group, const std::vector<const ComparedPoint*>& pts) {
  ErrorSummary e;
  e.group = group;
  double ss = 0, sum = 0;
  for (const auto* p : pts) {
    ++e.points;
    ss += p->error_percent * p->error_percent;
    sum += p->error_percent;
    e.max_abs_percent = std::max(e.max_abs_percent, std::abs(p->error_percent));
    if (std::isfinite(p->error_in_std_errors) && std::abs(p->error_in_std_errors) > 2) ++e.beyond_two_std_errors;
  }
  e.rms_percent = e.points ? std::sqrt(ss / e.points) : std::nan("");
  e.bias_percent = e.points ? sum / e.points : std::nan("");
  return e;
}

/// An evaluator version for prose (compare.json keeps it whole).
std::string shortened(const std::string& version) { return version.size() <= 72 ? version : version.substr(0, 69) + "..."; }

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s.empty() ? std::string("none") : s;
}

}  // namespace

CampaignComparison compare_campaigns(const fs::path& truth_dir, const fs::path& model_dir, const CampaignCompareOptions& options) {
  if (options.out_dir.empty()) throw InputError(where_compare, "no report directory given", "pass --out DIR");
  auto say = [&](const std::string& s) {
    if (options.progress) options.progress(s);
  };
  const CampaignRecord truth = read_campaign(truth_dir, "truth");
  const CampaignRecord model = read_campaign(model_dir, "model");
  CampaignComparison out;
  out.truth_backend = truth.backend;
  out.model_backend = model.backend;
  out.target_kg_s = truth.target_kg_s;

  // the two campaigns must be of the same card: case, target, factor set
  for (const char* k : {"material", "geometry", "run_mode"})
    if (truth.j.at("case").at(k) != model.j.at("case").at(k))
      throw InputError(where_compare, std::string("the campaigns are of different cases: ") + k + " '" +
                                          truth.j.at("case").at(k).get<std::string>() + "' (truth) against '" +
                                          model.j.at("case").at(k).get<std::string>() + "' (model)",
                       "compare two campaigns of the same card, run with different backends");
  if (truth.target_kg_s != model.target_kg_s || truth.target_rpm != model.target_rpm)
    throw InputError(where_compare, "the campaigns aim at different targets: " + fmt(truth.target_kg_s, 6) + " kg/s at " +
                                        fmt(truth.target_rpm, 6) + " r/min (truth) against " + fmt(model.target_kg_s, 6) + " kg/s at " +
                                        fmt(model.target_rpm, 6) + " r/min (model)",
                     "compare two campaigns of the same card, run with different backends");
  const auto tf = factor_names_of(truth), mf = factor_names_of(model);
  if (!tf.empty() && !mf.empty() && tf != mf)
    throw InputError(where_compare, "the campaigns screen different factors: " + join(tf) + " (truth) against " + join(mf) + " (model)",
                     "compare two campaigns of the same card, run with different backends");
  if (truth.backend == model.backend) out.notes.push_back("both campaigns ran on the '" + truth.backend + "' backend");
  out.truth_stopped = truth.stopped;
  out.model_stopped = model.stopped;
  if (!truth.stopped.empty()) out.findings.push_back("The truth campaign " + truth.stopped);
  if (!model.stopped.empty()) out.findings.push_back("The model campaign " + model.stopped);

  // ---- (a) significant factors --------------------------------------------------------------------------------
  out.truth_selected = truth.selected;
  out.model_selected = model.selected;
  {
    const std::set<std::string> a(truth.selected.begin(), truth.selected.end()), b(model.selected.begin(), model.selected.end());
    out.same_selected = a == b;
    for (const auto& s : truth.selected)
      if (!b.count(s)) out.only_in_truth.push_back(s);
    for (const auto& s : model.selected)
      if (!a.count(s)) out.only_in_model.push_back(s);
  }
  if (tf.empty() || mf.empty())
    out.findings.push_back("Significant factors: not compared (a campaign stopped before its screening analysis).");
  else
    out.findings.push_back(out.same_selected ? "Significant factors: the same (" + join(truth.selected) + ")."
                                           : "Significant factors differ: truth " + join(truth.selected) + ", model " + join(model.selected) +
                                                 " (only in truth: " + join(out.only_in_truth) + "; only in model: " + join(out.only_in_model) + ").");

  if (!tf.empty() && !mf.empty()) {
    auto effect_of = [](const CampaignRecord& r, const std::string& name, double& effect, double& p) {
      effect = p = std::nan("");
      for (const auto& e : r.j.at("screening").at("effects"))
        if (e.at("factor") == name) {
          effect = number_or_nan(e.at("effect"));
          p = e.contains("p") ? number_or_nan(e.at("p")) : std::nan("");
        }
    };
    for (const auto& name : tf) {
      EffectComparison e;
      e.factor = name;
      effect_of(truth, name, e.truth_effect, e.truth_p);
      effect_of(model, name, e.model_effect, e.model_p);
      e.selected_in_truth = std::find(truth.selected.begin(), truth.selected.end(), name) != truth.selected.end();
      e.selected_in_model = std::find(model.selected.begin(), model.selected.end(), name) != model.selected.end();
      out.effects.push_back(e);
    }
  }

  // ---- (b) optimum ----------------------------------------------------------------------------------------------
  std::string reason;
  std::optional<TruthSurface> surface;
  if (!truth.stopped.empty() && !truth.j.contains("response_surface")) reason = "the truth campaign " + truth.stopped;
  else surface = refit_truth_surface(truth, reason);
  if (surface && model.calibrated.empty()) {
    reason = "the model campaign has no optimum (" + (model.stopped.empty() ? std::string("no calibrated set recorded") : model.stopped) + ")";
    surface.reset();
  }
  std::map<std::string, double> half_range;
  if (surface) {
    for (std::size_t k = 0; k < surface->fit.factor_names.size(); ++k) half_range[surface->fit.factor_names[k]] = surface->fit.coding[k].half_range();
    if (surface->max_coefficient_rel_diff > 1e-6)
      out.notes.push_back("the truth surface refitted from its design points differs from the recorded fit by up to " +
                          fmt(100 * surface->max_coefficient_rel_diff, 3) + " % in a coefficient");
  }
  for (const auto& name : tf.empty() ? mf : tf) {
    FactorOptimum f;
    f.name = name;
    f.truth_value = truth.calibrated.count(name) ? truth.calibrated.at(name) : std::nan("");
    f.model_value = model.calibrated.count(name) ? model.calibrated.at(name) : std::nan("");
    f.selected_in_truth = std::find(truth.selected.begin(), truth.selected.end(), name) != truth.selected.end();
    f.selected_in_model = std::find(model.selected.begin(), model.selected.end(), name) != model.selected.end();
    f.difference = f.model_value - f.truth_value;
    f.difference_in_truth_half_ranges = half_range.count(name) ? f.difference / half_range.at(name) : std::nan("");
    out.optimum.push_back(f);
  }
  if (surface) {
    const auto& fit = surface->fit;
    Eigen::VectorXd x(static_cast<Eigen::Index>(fit.factor_names.size()));
    bool have = true;
    for (std::size_t k = 0; k < fit.factor_names.size(); ++k) {
      if (!model.calibrated.count(fit.factor_names[k])) have = false;
      else x(static_cast<Eigen::Index>(k)) = model.calibrated.at(fit.factor_names[k]);
    }
    const double confidence = truth.j.contains("verification") ? truth.j.at("verification").value("confidence", 0.95) : 0.95;
    if (!have) {
      out.cross_check_reason = "the model campaign has no calibrated value for a factor of the truth surface";
    } else if (!fit.has_residual_df) {
      out.cross_check_reason = "the truth surface has no residual degrees of freedom (no prediction interval)";
    } else {
      const auto pr = stats::predict(fit, x, false, confidence);
      out.cross_check_available = true;
      out.truth_surface_at_model_optimum_kg_s = pr.value;
      out.pi_low_kg_s = pr.pi_low;
      out.pi_high_kg_s = pr.pi_high;
      out.max_abs_coded = pr.coded.cwiseAbs().maxCoeff();
      out.target_inside_pi = truth.target_kg_s >= pr.pi_low && truth.target_kg_s <= pr.pi_high;
      // the factors the truth surface leaves out: the model's values differ from the truth's holds?
      std::vector<std::string> differing_holds;
      for (const auto& f : out.optimum)
        if (std::find(fit.factor_names.begin(), fit.factor_names.end(), f.name) == fit.factor_names.end() &&
            std::abs(f.difference) > 1e-12 * std::max(1.0, std::abs(f.truth_value)))
          differing_holds.push_back(f.name);
      std::ostringstream s;
      s << "Optimum: the truth surface predicts " << fmt(pr.value, 5) << " kg/s at the model's optimum, " << fmt(100 * confidence, 3)
        << " % PI [" << fmt(pr.pi_low, 5) << ", " << fmt(pr.pi_high, 5) << "]: the target " << fmt(truth.target_kg_s, 4) << " kg/s is "
        << (out.target_inside_pi ? "inside it (the model optimum is consistent with the truth within its uncertainty)"
                                 : "outside it (the model optimum is not a truth solution within its uncertainty)");
      if (out.max_abs_coded > 1 + 1e-9)
        s << "; the point lies outside the truth design (largest coded coordinate " << fmt(out.max_abs_coded, 3)
          << "), so the interval is an extrapolation";
      if (!differing_holds.empty()) s << "; factors outside the truth surface set differently by the model: " << join(differing_holds);
      s << ".";
      out.findings.push_back(s.str());
      // the interval rests on the surface's residual mean square (few degrees of freedom); the truth runs' own
      // standard errors are an independent estimate of the run-to-run scatter
      std::vector<double> se;
      for (const auto& p : truth.j.at("points"))
        if (p.at("stage") == "response_surface" && p.at("ok").get<bool>() && p.at("std_error_kg_s").is_number())
          se.push_back(p.at("std_error_kg_s").get<double>());
      if (!se.empty()) {
        std::sort(se.begin(), se.end());
        const double run_se = se[se.size() / 2];
        out.truth_residual_sd_kg_s = std::sqrt(fit.mse);
        out.truth_run_std_error_kg_s = run_se;
        if (std::sqrt(fit.mse) < 0.5 * run_se)
          out.notes.push_back("the truth surface's residual sd " + fmt(std::sqrt(fit.mse), 3) + " kg/s (" + std::to_string(fit.residual_df) +
                              " df) is below half the median standard error of its runs, " + fmt(run_se, 3) +
                              " kg/s: the prediction interval at the model optimum is likely too narrow");
      }
    }
  } else {
    out.cross_check_reason = reason;
  }
  if (!out.cross_check_available) out.findings.push_back("Optimum: not cross-checked (" + out.cross_check_reason + ").");

  // ---- (c) the model at every truth point -----------------------------------------------------------------------
  std::unique_ptr<Evaluator> own;
  Evaluator* ev = options.model_evaluator;
  if (ev == nullptr) {
    if (model.card.empty() || !fs::exists(model.card))
      throw InputError(where_compare, "the model campaign's card '" + model.card + "' (recorded in " + (model.dir / "campaign.json").string() +
                                          ") does not exist",
                       "restore the card at that path, or run the model campaign again from where its card now is");
    CampaignCard card = load_campaign_card(model.card);
    card.backend = model.backend;  // `auger study --backend` overrides the card's backend
    own = make_evaluator(card);
    ev = own.get();
  }
  out.model_version_matches = ev->version() == model.version;
  if (!out.model_version_matches)
    out.notes.push_back("the model evaluator rebuilt now (" + ev->version() + ") is not the one the model campaign ran (" + model.version +
                        "): its card or model file changed since; the errors below are those of the current model");
  auto run_model = [&](const Json& p, std::string& why) {
    EvaluationInput in;
    in.case_id = truth.j.at("case").at("material").get<std::string>() + "|" + truth.j.at("case").at("geometry").get<std::string>() + "|" +
                 truth.j.at("case").at("run_mode").get<std::string>();
    for (const auto& [k, v] : p.at("parameters").items()) in.parameters[k] = v.get<double>();
    in.speed_rpm = p.at("speed_rpm").get<double>();
    in.seed = p.contains("seeds") && !p.at("seeds").empty() ? p.at("seeds")[0].get<std::uint64_t>() : 1;
    const auto r = ev->evaluate(in);
    if (!r.ok()) {
      why = r.reason;
      return std::nan("");
    }
    return r.mass_flow_kg_s;
  };
  // self-check: the rebuilt evaluator reproduces the model campaign's own recorded points
  {
    double worst = 0;
    int n = 0;
    for (const auto& p : model.j.at("points")) {
      if (!p.at("ok").get<bool>() || p.at("runs_kg_s").size() != 1) continue;  // replicated (noisy) points are not reproducible one by one
      std::string why;
      const double v = run_model(p, why), rec = p.at("mass_flow_kg_s").get<double>();
      if (!std::isfinite(v)) continue;
      worst = std::max(worst, std::abs(v - rec) / std::max(std::abs(rec), 1e-300));
      ++n;
    }
    out.model_reproduction_points = n;
    out.model_reproduction_max_rel = n ? worst : std::nan("");
  }
  say("model at " + std::to_string(truth.j.at("points").size()) + " truth points");
  for (const auto& p : truth.j.at("points")) {
    ComparedPoint c;
    c.stage = p.at("stage").get<std::string>();
    c.point = p.at("point").get<int>();
    c.speed_rpm = p.at("speed_rpm").get<double>();
    c.truth_kg_s = number_or_nan(p.at("mass_flow_kg_s"));
    c.truth_std_error_kg_s = number_or_nan(p.at("std_error_kg_s"));
    if (!p.at("ok").get<bool>()) {
      c.model_kg_s = std::nan("");
      c.reason = "truth run failed: " + p.value("reason", std::string());
    } else {
      c.model_kg_s = run_model(p, c.reason);
      if (!c.reason.empty()) c.reason = "model failed: " + c.reason;
    }
    c.ok = std::isfinite(c.truth_kg_s) && std::isfinite(c.model_kg_s) && c.truth_kg_s != 0;
    c.error_percent = c.ok ? 100 * (c.model_kg_s - c.truth_kg_s) / c.truth_kg_s : std::nan("");
    c.error_in_std_errors = c.ok && std::isfinite(c.truth_std_error_kg_s) && c.truth_std_error_kg_s > 0
                                ? (c.model_kg_s - c.truth_kg_s) / c.truth_std_error_kg_s
                                : std::nan("");
    out.points.push_back(c);
  }
  {
    std::vector<std::string> stages;
    for (const auto& c : out.points)
      if (std::find(stages.begin(), stages.end(), c.stage) == stages.end()) stages.push_back(c.stage);
    std::vector<const ComparedPoint*> all;
    for (const auto& s : stages) {
      std::vector<const ComparedPoint*> g;
      for (const auto& c : out.points)
        if (c.ok && c.stage == s) g.push_back(&c);
      all.insert(all.end(), g.begin(), g.end());
      out.errors.push_back(summarise(s, g));
    }
    out.errors.push_back(summarise("all", all));
    const auto& e = out.errors.back();
    const int not_ok = static_cast<int>(out.points.size()) - e.points;
    out.findings.push_back("Model error at the " + std::to_string(e.points) + " truth points: rms " + fmt(e.rms_percent, 3) + " %, bias " +
                           fmt(e.bias_percent, 3) + " %, largest " + fmt(e.max_abs_percent, 3) + " %; " + std::to_string(e.beyond_two_std_errors) +
                           " points differ by more than two truth standard errors" +
                           (not_ok ? "; " + std::to_string(not_ok) + " point(s) without a value on one side" : "") + ".");
  }

  // ---- report ---------------------------------------------------------------------------------------------------
  io::ensure_writable_directory(options.out_dir);
  const bool charts = options.charts && io::chart_renderer_available();
  Json j;
  j["truth"] = {{"dir", truth_dir.string()}, {"backend", truth.backend}, {"evaluator_version", truth.version},
                {"stopped", truth.stopped.empty() ? Json(nullptr) : Json(truth.stopped)}};
  j["model"] = {{"dir", model_dir.string()}, {"backend", model.backend}, {"evaluator_version", model.version},
                {"stopped", model.stopped.empty() ? Json(nullptr) : Json(model.stopped)},
                {"rebuilt_version_matches", out.model_version_matches},
                {"reproduction", {{"points", out.model_reproduction_points}, {"max_relative_difference", json_number(out.model_reproduction_max_rel)}}}};
  j["target_kg_s"] = truth.target_kg_s;
  j["selected"] = {{"truth", truth.selected}, {"model", model.selected}, {"same", out.same_selected},
                   {"only_in_truth", out.only_in_truth}, {"only_in_model", out.only_in_model}};
  Json fj = Json::array();
  for (const auto& e : out.effects)
    fj.push_back({{"factor", e.factor}, {"truth_effect_kg_s", json_number(e.truth_effect)}, {"truth_p", json_number(e.truth_p)},
                  {"model_effect_kg_s", json_number(e.model_effect)}, {"model_p", json_number(e.model_p)},
                  {"selected_in_truth", e.selected_in_truth}, {"selected_in_model", e.selected_in_model}});
  j["screening_effects"] = fj;
  Json oj = Json::array();
  for (const auto& f : out.optimum)
    oj.push_back({{"factor", f.name}, {"truth", json_number(f.truth_value)}, {"model", json_number(f.model_value)},
                  {"selected_in_truth", f.selected_in_truth}, {"selected_in_model", f.selected_in_model},
                  {"difference", json_number(f.difference)}, {"difference_in_truth_half_ranges", json_number(f.difference_in_truth_half_ranges)}});
  j["optimum"] = oj;
  j["truth_surface_at_model_optimum"] =
      out.cross_check_available
          ? Json{{"available", true}, {"predicted_kg_s", json_number(out.truth_surface_at_model_optimum_kg_s)},
                 {"pi_low_kg_s", json_number(out.pi_low_kg_s)}, {"pi_high_kg_s", json_number(out.pi_high_kg_s)},
                 {"target_inside_pi", out.target_inside_pi}, {"max_abs_coded", json_number(out.max_abs_coded)},
                 {"extrapolated", out.max_abs_coded > 1 + 1e-9}, {"truth_residual_sd_kg_s", json_number(out.truth_residual_sd_kg_s)},
                 {"truth_run_std_error_kg_s", json_number(out.truth_run_std_error_kg_s)}}
          : Json{{"available", false}, {"reason", out.cross_check_reason}};
  Json pj = Json::array();
  io::CsvWriter w({"stage", "point", "speed_rpm", "truth_kg_s", "truth_std_error_kg_s", "model_kg_s", "error_percent", "error_in_std_errors", "status"});
  for (const auto& c : out.points) {
    pj.push_back({{"stage", c.stage}, {"point", c.point}, {"speed_rpm", c.speed_rpm}, {"truth_kg_s", json_number(c.truth_kg_s)},
                  {"truth_std_error_kg_s", json_number(c.truth_std_error_kg_s)}, {"model_kg_s", json_number(c.model_kg_s)},
                  {"error_percent", json_number(c.error_percent)}, {"error_in_std_errors", json_number(c.error_in_std_errors)}, {"ok", c.ok}});
    auto num = [](double v) { return std::isfinite(v) ? io::format_double(v) : std::string(); };
    w.row(std::vector<std::string>{c.stage, std::to_string(c.point), io::format_double(c.speed_rpm), num(c.truth_kg_s), num(c.truth_std_error_kg_s),
                                   num(c.model_kg_s), num(c.error_percent), num(c.error_in_std_errors), c.ok ? "ok" : c.reason});
  }
  j["points"] = pj;
  Json ej = Json::array();
  for (const auto& e : out.errors)
    ej.push_back({{"group", e.group}, {"points", e.points}, {"rms_percent", json_number(e.rms_percent)}, {"bias_percent", json_number(e.bias_percent)},
                  {"max_abs_percent", json_number(e.max_abs_percent)}, {"beyond_two_std_errors", e.beyond_two_std_errors}});
  j["errors"] = ej;
  j["findings"] = out.findings;
  j["notes"] = out.notes;

  std::ostringstream md;
  md << "# Campaign comparison: " << truth.backend << " (truth) against " << model.backend << " (model)\n\n"
     << "Truth: `" << truth_dir.string() << "` (" << shortened(truth.version) << "). Model: `" << model_dir.string() << "` ("
     << shortened(model.version) << "). Target " << fmt(truth.target_kg_s, 4) << " kg/s at " << fmt(truth.target_rpm, 4) << " r/min.\n\n## Findings\n\n";
  for (const auto& f : out.findings) md << "- " << f << "\n";
  if (!out.effects.empty()) {
    md << "\n## Screening effects (kg/s, mean at the high level minus mean at the low level)\n\n"
       << "| factor | truth effect | truth p | model effect | model p | model − truth | selected (truth/model) |\n|---|---:|---:|---:|---:|---:|---|\n";
    for (const auto& e : out.effects)
      md << "| " << e.factor << " | " << fmt(e.truth_effect, 4) << " | " << (std::isfinite(e.truth_p) ? fmt_p(e.truth_p) : "–") << " | "
         << fmt(e.model_effect, 4) << " | " << (std::isfinite(e.model_p) ? fmt_p(e.model_p) : "–") << " | "
         << fmt(e.model_effect - e.truth_effect, 3) << " | " << (e.selected_in_truth ? "yes" : "no") << "/" << (e.selected_in_model ? "yes" : "no")
         << " |\n";
  }
  md << "\n## Calibrated parameters\n\n| factor | truth | model | model − truth | in truth half-ranges | selected (truth/model) |\n"
     << "|---|---:|---:|---:|---:|---|\n";
  auto cell = [](double v, int digits) { return std::isfinite(v) ? fmt(v, digits) : std::string("–"); };
  for (const auto& f : out.optimum)
    md << "| " << f.name << " | " << cell(f.truth_value, 5) << " | " << cell(f.model_value, 5) << " | " << cell(f.difference, 3) << " | "
       << (std::isfinite(f.difference_in_truth_half_ranges) ? fmt(f.difference_in_truth_half_ranges, 3) : "") << " | "
       << (f.selected_in_truth ? "yes" : "no") << "/" << (f.selected_in_model ? "yes" : "no") << " |\n";
  md << "\n## Model error at the truth points\n\n| stage | points | rms % | bias % | max abs % | beyond 2 SE |\n|---|---:|---:|---:|---:|---:|\n";
  for (const auto& e : out.errors)
    md << "| " << e.group << " | " << e.points << " | " << fmt(e.rms_percent, 3) << " | " << fmt(e.bias_percent, 3) << " | "
       << fmt(e.max_abs_percent, 3) << " | " << e.beyond_two_std_errors << " |\n";
  md << "\nEvery point: compare_points.csv. The model evaluator rebuilt from the model campaign's card "
     << (out.model_version_matches ? "is" : "is **not**") << " the one that campaign ran; it reproduces "
     << out.model_reproduction_points << " of that campaign's own recorded points to a relative "
     << (out.model_reproduction_points ? fmt(out.model_reproduction_max_rel, 3) : std::string("(none)")) << ".\n\n";
  io::write_file_atomic(options.out_dir / "compare_points.csv", w.str());
  out.files.push_back("compare_points.csv");
  if (charts) {
    io::XYChart pa{"Model against truth at every truth point", truth.backend + " mass flow (kg/s)", model.backend + " mass flow (kg/s)", {}, {}, true};
    bool any = false;
    std::vector<std::string> stages;
    for (const auto& e : out.errors)
      if (e.group != "all") stages.push_back(e.group);
    for (const auto& s : stages) {
      io::Series se{s, {}, {}, {}, io::SeriesStyle::Points};
      for (const auto& c : out.points)
        if (c.ok && c.stage == s) {
          se.x.push_back(c.truth_kg_s);
          se.y.push_back(c.model_kg_s);
          any = true;
        }
      if (!se.x.empty()) pa.series.push_back(se);
    }
    if (any) {  // equal_axes draws the y = x line
      io::render_png(pa, options.out_dir / "compare_parity.png", 700, 700);
      out.files.push_back("compare_parity.png");
      md << "![Parity](compare_parity.png)\n\n";
      io::XYChart er{"Model error at the truth points", "point (evaluation order)", "(model − truth) / truth (%)", {}, {}, false};
      int k = 0;
      std::map<std::string, io::Series> by;
      for (const auto& c : out.points) {
        ++k;
        if (!c.ok) continue;
        auto& se = by.try_emplace(c.stage, io::Series{c.stage, {}, {}, {}, io::SeriesStyle::Points}).first->second;
        se.x.push_back(k);
        se.y.push_back(c.error_percent);
      }
      for (const auto& s : stages)
        if (by.count(s)) er.series.push_back(by.at(s));
      er.lines.push_back({0.0, "", true});
      io::render_png(er, options.out_dir / "compare_errors.png", 900, 500);
      out.files.push_back("compare_errors.png");
      md << "![Errors](compare_errors.png)\n\n";
    }
  }
  if (!out.notes.empty()) {
    md << "## Notes\n\n";
    for (const auto& n : out.notes) md << "- " << n << "\n";
    md << "\n";
  }
  out.files.push_back("compare.json");
  out.files.push_back("compare.md");
  j["files"] = out.files;
  io::write_json(options.out_dir / "compare.json", j);
  io::write_file_atomic(options.out_dir / "compare.md", md.str());
  return out;
}

}  // namespace auger::pipeline
