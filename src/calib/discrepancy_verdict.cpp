// The verdict of the discrepancy analysis: none | explained | ambiguous | unexplained (discrepancy_verdict.hpp).
#include "auger/calib/discrepancy_verdict.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include "auger/core/text.hpp"

namespace auger::calib {

std::string to_string(Verdict verdict) {
  switch (verdict) {
    case Verdict::none:
      return "none";
    case Verdict::explained:
      return "explained";
    case Verdict::ambiguous:
      return "ambiguous";
    case Verdict::unexplained:
      return "unexplained";
  }
  return "none";
}

namespace {

std::string fmt(double v, int significant = 3) { return format_significant(v, significant); }
std::string fmt_p(double p) { return format_p_value(p); }

const Mechanism* mechanism_named(const std::vector<std::unique_ptr<Mechanism>>& library, const std::string& name) {
  for (const auto& m : library)
    if (m->name() == name) return m.get();
  return nullptr;
}

/// The member that represents `family` in the verdict (the one not superseded).
const CandidateResult* representative(const DiscrepancyReport& rep, const std::string& family) {
  for (const auto& c : rep.candidates)
    if (c.family == family && c.applicable && !c.superseded) return &c;
  for (const auto& c : rep.candidates)
    if (c.family == family) return &c;
  return &rep.candidates.front();
}

/// Members of one family (a nested form and its shaped generalisation) count once: the family is represented by its
/// member with the lowest AICc among those that explain, or, when none explains, by its lowest-AICc member. A shaped
/// member explains only with its shape exponent identified (interval excluding the nested value 1), so otherwise the
/// nested member is the one reported. The others are marked superseded.
void mark_superseded_members(DiscrepancyReport& rep) {
  // A chosen exponent is identified when its likelihood-ratio interval {m : 2 ln LR(m) < chi2_1(0.95) = 3.841} over the
  // set {1, 2} excludes the nested value: n ln(RSS_nested / RSS_shaped) >= 3.841 (Gaussian errors, Wilks 1938).
  constexpr double kChi2OneDf95 = 3.841;
  for (auto& c : rep.candidates) {
    if (!c.applicable || c.chosen_shape_parameters == 0) continue;
    const auto nested = std::find_if(rep.candidates.begin(), rep.candidates.end(),
                                     [&](const auto& b) { return b.name == c.family && b.applicable; });
    const double lr = nested == rep.candidates.end()
                          ? 0.0
                          : static_cast<double>(rep.n) * std::log(nested->rss / c.rss);
    if (!(lr >= kChi2OneDf95) && c.unidentified.empty()) {
      c.unidentified = "the likelihood-ratio interval of the shape exponent includes the nested value 1 (2 ln LR = " +
                       fmt(lr, 3) + " < 3.84): the nested " + c.family + " is reported";
      c.explains = false;
    }
  }
  std::map<std::string, std::size_t> best;
  for (std::size_t i = 1; i < rep.candidates.size(); ++i) {
    const auto& c = rep.candidates[i];
    if (!c.applicable) continue;
    const auto it = best.find(c.family);
    if (it == best.end()) {
      best.emplace(c.family, i);
      continue;
    }
    const auto& b = rep.candidates[it->second];
    if ((c.explains && !b.explains) || (c.explains == b.explains && c.aicc < b.aicc)) it->second = i;
  }
  for (std::size_t i = 1; i < rep.candidates.size(); ++i) {
    auto& c = rep.candidates[i];
    const auto it = best.find(c.family);
    c.superseded = c.applicable && it != best.end() && it->second != i;
  }
}

bool speed_only(const std::string& name) {
  return name == "clearance_backflow" || name == "intake_saturation" || name == "centrifugal_rolloff";
}

/// What besides flow vs speed tells a mechanism from the others.
std::string auxiliary_hint(const std::string& name) {
  if (name == "clearance_backflow")
    return "clearance_backflow: a run with a changed flight–tube clearance (the leak scales with the gap), or low "
           "speeds, "
           "where a constant leak is the largest fraction of the flow";
  if (name == "intake_saturation")
    return "intake_saturation: fill and torque per revolution at the top speeds (under-filled flights at the intake "
           "give "
           "lower fill and torque), or a higher hopper level";
  if (name == "centrifugal_rolloff")
    return "centrifugal_rolloff: speeds above the highest measured (the loss keeps growing with the Froude number) "
           "with "
           "the flights full (fill kept)";
  if (name == "bulk_density_drift")
    return "bulk_density_drift: runs at a held hopper level in a different run order (a drift with head or time moves "
           "with them)";
  if (name == "moisture_cohesion") return "moisture_cohesion: runs at controlled moisture";
  return name;
}

Eigen::VectorXd adjusted(const Eigen::VectorXd& baseline, BaselineFreedom f, const Eigen::VectorXd& x) {
  Eigen::Index i = 0;
  const bool scale = f == BaselineFreedom::scale || f == BaselineFreedom::scale_and_offset;
  const bool offset = f == BaselineFreedom::offset || f == BaselineFreedom::scale_and_offset;
  const double a = scale ? x(i++) : 1.0;
  const double b = offset ? x(i++) : 0.0;
  return (a * baseline.array() + b).matrix();
}

/// Where the fitted speed-only mechanisms of `tied` differ most on 0.5 x lowest to 1.5 x highest measured speed (the
/// baseline extended by its least-squares line in speed), plus each mechanism's auxiliary measurement.
std::string separating_measurement(const DiscrepancyReport& rep, const MeasuredData& data, BaselineFreedom freedom,
                                   const std::vector<std::unique_ptr<Mechanism>>& library, double noise_sd) {
  std::vector<const CandidateResult*> tied;
  for (const auto& name : rep.ambiguous_with) tied.push_back(representative(rep, name));
  std::string out;
  std::vector<const CandidateResult*> by_speed;
  for (const auto* c : tied)
    if (speed_only(c->family)) by_speed.push_back(c);
  if (by_speed.size() >= 2) {
    const auto n = data.speed_rpm.size();
    Eigen::MatrixXd x(n, 2);
    x.col(0).setOnes();
    x.col(1) = data.speed_rpm;
    const Eigen::Vector2d line = x.colPivHouseholderQr().solve(data.baseline_kg_s);
    const double lo = 0.5 * data.speed_rpm.minCoeff(), hi = 1.5 * data.speed_rpm.maxCoeff();
    constexpr int kGrid = 121;
    MeasuredData grid;
    grid.speed_rpm.resize(kGrid);
    for (int i = 0; i < kGrid; ++i) grid.speed_rpm(i) = lo + (hi - lo) * i / (kGrid - 1);
    grid.baseline_kg_s = (line(0) + line(1) * grid.speed_rpm.array()).matrix();
    grid.mass_flow_kg_s = Eigen::VectorXd::Zero(kGrid);
    const int kf = freedom_parameter_count(freedom);
    std::vector<Eigen::VectorXd> predictions;
    for (const auto* c : by_speed) {
      const Mechanism* m = mechanism_named(library, c->name);
      const Eigen::VectorXd q = adjusted(grid.baseline_kg_s, freedom, c->fitted_x);
      predictions.push_back(m->apply(grid, q, c->fitted_x.tail(c->fitted_x.size() - kf)));
    }
    double best = 0, best_rpm = 0, in_range = 0, in_range_rpm = 0;
    std::string pair;
    for (std::size_t a = 0; a < predictions.size(); ++a)
      for (std::size_t b = a + 1; b < predictions.size(); ++b)
        for (int i = 0; i < kGrid; ++i) {
          const double d = std::abs(predictions[a](i) - predictions[b](i));
          const double s = grid.speed_rpm(i);
          if (d > best) {
            best = d;
            best_rpm = s;
            pair = by_speed[a]->name + " and " + by_speed[b]->name;
          }
          if (s >= data.speed_rpm.minCoeff() && s <= data.speed_rpm.maxCoeff() && d > in_range) {
            in_range = d;
            in_range_rpm = s;
          }
        }
    out = "measure at about " + fmt(best_rpm) + " r/min" +
          (best_rpm > data.speed_rpm.maxCoeff()   ? " (above the highest measured speed)"
           : best_rpm < data.speed_rpm.minCoeff() ? " (below the lowest measured speed)"
                                                  : "") +
          ", where the fitted " + pair + " differ by " + fmt(best) + " kg/s (" + fmt(best / noise_sd, 2) +
          " noise SD; inside the measured range at most " + fmt(in_range) + " kg/s at " + fmt(in_range_rpm) +
          " r/min; the baseline extended by its straight line in speed)";
  }
  for (const auto* c : tied) out += (out.empty() ? "" : "; ") + auxiliary_hint(c->family);
  return out;
}

/// Why a fitted mechanism does not explain the data, in words.
std::string why_not(const CandidateResult& c, const DiscrepancyOptions& o) {
  if (!c.applicable) return "not applicable (" + c.not_applicable_reason + ")";
  if (!c.converged) return "the fit did not converge";
  if (!c.implausible.empty()) return "not physical (" + c.implausible + ")";
  if (!c.passes_threshold)
    return "not better than the baseline by the threshold (F-test p " + fmt_p(c.f_test.p_value) + ", ΔAICc " +
           fmt(c.delta_aicc, 2) + "; needs p < " + fmt(o.alpha) + " and ΔAICc > " + fmt(o.min_delta_aicc) + ")";
  if (!c.unidentified.empty()) return "not identified: " + c.unidentified;
  if (!c.checks.all_pass) return "its own residuals fail " + c.checks.failed_text();
  if (c.superseded) return "explains, but the " + c.family + " family's other member fits better (lower AICc)";
  return "explains";
}

std::string what_is_wrong(const DiscrepancyReport& rep, const MeasuredData& data) {
  const auto& g = rep.gp;
  const auto& base = rep.baseline;
  std::string s = "the baseline's residuals fail " + base.checks.failed_text() + "; RMS residual " + fmt(base.rmse) +
                  " kg/s (" + fmt(100 * base.rmse / data.mass_flow_kg_s.mean(), 2) + " % of the mean flow)";
  if (!g.available) return s;
  double lo = 0, hi = 0;
  bool any = false;
  for (const auto& l : g.levels) {
    const bool significant = l.ci95_low > l.baseline_kg_s || l.ci95_high < l.baseline_kg_s;
    if (!significant) continue;
    if (!any) lo = l.speed_rpm;
    hi = l.speed_rpm;
    any = true;
  }
  double at_base = 1;
  for (const auto& l : g.levels)
    if (l.speed_rpm == g.largest_correction_at_rpm) at_base = l.baseline_kg_s;
  s += "; over speed the discrepancy is largest at " + fmt(g.largest_correction_at_rpm) + " r/min (" +
       fmt(g.largest_correction_kg_s) + " kg/s, " + fmt(100 * g.largest_correction_kg_s / at_base, 2) +
       " % of the baseline)";
  s += any ? ", its 95 % interval excludes zero from " + fmt(lo) + " to " + fmt(hi) + " r/min"
           : ", no speed level's 95 % interval excludes zero";
  if (g.hyper.uses_time)
    s += "; in time_s the discrepancy moves by " + fmt(g.time_part_range_kg_s) + " kg/s over the campaign (" +
         fmt(g.time_part_range_kg_s / std::max(g.hyper.noise_sd_kg_s, 1e-300), 2) + " noise SD)";
  return s;
}

void baseline_sentences(DiscrepancyReport& rep, const MeasuredData& data) {
  const auto& base = rep.baseline;
  auto& s = rep.summary;
  s.push_back("Baseline '" + data.baseline_name + "' with freedom " + to_string(rep.freedom) + " on " +
              std::to_string(rep.n) + " rows at " + std::to_string(rep.speed_levels) + " speeds: RMSE " +
              fmt(base.rmse) + " kg/s, " + rep.loo_scheme + " RMSE " + fmt(base.loo_rmse) +
              " kg/s, bias (measured - predicted) " + fmt(base.bias) + " kg/s.");
  for (const auto& p : rep.before.patterns) s.push_back("Residual pattern: " + p + ".");
  for (const auto& c : rep.candidates)
    if (!c.applicable) s.push_back("Skipped " + c.name + ": " + c.not_applicable_reason + ".");
  const auto& ch = base.checks;
  s.push_back(std::string("Residual checks of the baseline") +
              (ch.ar1_modelled ? " (GLS with AR(1) in time_s, rho = " + fmt(ch.ar1_rho, 2) + ")" : std::string()) +
              ", each at " + fmt(ch.per_check_alpha, 2) + " (family " + fmt(ch.family_alpha, 2) +
              "): " + (ch.all_pass ? "all pass." : "failed " + ch.failed_text() + "."));
}

void explained_sentences(DiscrepancyReport& rep) {
  auto& s = rep.summary;
  const auto& ch = rep.candidates[rep.chosen];
  const auto& base = rep.baseline;
  s.push_back("Verdict: explained by " + ch.family + (ch.name == ch.family ? "" : " (member " + ch.name + ")") + " — " +
              ch.explanation + ".");
  s.push_back("Physical reading: " + ch.reading + ".");
  s.push_back("Gain: " + rep.loo_scheme + " RMSE " + fmt(base.loo_rmse) + " -> " + fmt(ch.loo_rmse) + " kg/s (" +
              fmt(100 * (1 - ch.loo_rmse / base.loo_rmse), 2) + " % lower), F-test p " + fmt_p(ch.f_test.p_value) +
              ", ΔAICc " + fmt(ch.delta_aicc, 3) + "; its residuals pass every check.");
  if (!(ch.loo_rmse < base.loo_rmse))
    s.push_back("Caution: with one speed level held out, the refitted " + ch.name +
                " predicts it worse than the baseline (" + rep.loo_scheme + " RMSE " + fmt(ch.loo_rmse) + " vs " +
                fmt(base.loo_rmse) + " kg/s): trust it inside the measured range, do not extrapolate it.");
  for (const auto& p : rep.after.patterns) s.push_back("After the extension: " + p + ".");
}

void unexplained_sentences(DiscrepancyReport& rep, const DiscrepancyOptions& options) {
  auto& s = rep.summary;
  s.push_back("Verdict: unexplained — the baseline is rejected and no mechanism of the library explains the data.");
  s.push_back("What is wrong: " + rep.what_is_wrong + ".");
  for (const auto& c : rep.candidates)
    if (c.name != "none" && c.applicable) s.push_back("Not " + c.name + ": " + why_not(c, options) + ".");
  const auto& g = rep.gp;
  if (!g.available) {
    s.push_back("No non-parametric discrepancy: " + g.note + ".");
    return;
  }
  std::string levels;
  for (const auto& l : g.levels)
    levels += (levels.empty() ? "" : "; ") + fmt(l.speed_rpm) + " r/min " + fmt(l.corrected_kg_s) + " kg/s (95 % " +
              fmt(l.ci95_low) + " to " + fmt(l.ci95_high) + ")";
  s.push_back("Non-parametric discrepancy (" + g.note + "): " + rep.loo_scheme + " RMSE " + fmt(g.baseline_loo_rmse) +
              " -> " + fmt(g.loo_rmse) + " kg/s (" + fmt(g.loo_gain_percent, 2) +
              " % lower). Corrected prediction: " + levels + ".");
}

}  // namespace

void decide_verdict(DiscrepancyReport& rep, const MeasuredData& data, const DiscrepancyOptions& options,
                    const std::vector<std::unique_ptr<Mechanism>>& library,
                    const std::vector<std::vector<std::size_t>>& holdouts) {
  const std::size_t n = data.size();
  CandidateResult& base = rep.candidates.front();
  for (auto& c : rep.candidates) {
    if (!c.applicable) continue;
    c.delta_aicc = base.aicc - c.aicc;
    if (c.name == "none") continue;
    c.f_test = nested_f_test(base.rss, base.k, c.rss, c.k, n);
    c.passes_threshold = c.converged && c.implausible.empty() && c.f_test.available &&
                         c.f_test.p_value < options.alpha && c.delta_aicc > options.min_delta_aicc &&
                         (!options.require_loo_gain || c.loo_rmse < base.loo_rmse);
    c.explains = c.passes_threshold && c.unidentified.empty() && c.checks.all_pass;
  }
  rep.baseline = base;
  rep.chosen = 0;
  mark_superseded_members(rep);
  if (base.checks.all_pass) {
    rep.verdict = Verdict::none;
  } else {
    std::vector<std::size_t> explaining;
    for (std::size_t i = 1; i < rep.candidates.size(); ++i)
      if (rep.candidates[i].explains && !rep.candidates[i].superseded) explaining.push_back(i);
    std::sort(explaining.begin(), explaining.end(),
              [&](auto a, auto b) { return rep.candidates[a].aicc < rep.candidates[b].aicc; });
    if (explaining.empty()) {
      rep.verdict = Verdict::unexplained;
    } else {
      const double best = rep.candidates[explaining.front()].aicc;
      for (auto i : explaining)
        if (rep.candidates[i].aicc - best < options.ambiguity_delta_aicc)
          rep.ambiguous_with.push_back(rep.candidates[i].family);
      // A mechanism that fits as well or better and passes the checks, but whose parameters are not identified, is a
      // rival too: naming the worse-fitting one alone would be a confident wrong name.
      for (std::size_t i = 1; i < rep.candidates.size(); ++i) {
        const auto& c = rep.candidates[i];
        if (!c.superseded && c.passes_threshold && !c.explains && c.checks.all_pass &&
            c.aicc - best < options.ambiguity_delta_aicc)
          rep.ambiguous_with.push_back(c.family);
      }
      if (rep.ambiguous_with.size() >= 2) {
        rep.verdict = Verdict::ambiguous;
      } else {
        rep.verdict = Verdict::explained;
        rep.chosen = explaining.front();
        rep.selected = rep.candidates[rep.chosen].family;
        rep.selected_member = rep.candidates[rep.chosen].name;
        rep.ambiguous_with.clear();
      }
    }
  }
  rep.candidates[rep.chosen].chosen = true;
  rep.before = diagnose_residuals(data, base.predicted, base.k, rep.speed_group, options.diagnostic_alpha);
  const auto& ch = rep.candidates[rep.chosen];
  rep.after = diagnose_residuals(data, ch.predicted, ch.k, rep.speed_group, options.diagnostic_alpha);

  baseline_sentences(rep, data);
  switch (rep.verdict) {
    case Verdict::none:
      rep.summary.push_back("Verdict: none — the baseline passes every residual check; trust it within its RMSE of " +
                            fmt(base.rmse) + " kg/s.");
      break;
    case Verdict::explained:
      explained_sentences(rep);
      break;
    case Verdict::ambiguous: {
      const auto& best = *representative(rep, rep.ambiguous_with.front());
      const double noise_sd = std::sqrt(best.rss / std::max(1.0, static_cast<double>(n) - best.k));
      rep.separating_measurement = separating_measurement(rep, data, options.freedom, library, noise_sd);
      std::string names, readings;
      for (const auto& name : rep.ambiguous_with) {
        names += (names.empty() ? "" : ", ") + name;
        const CandidateResult& c = *representative(rep, name);
        readings += (readings.empty() ? "" : "; ") + name + (c.name == name ? "" : " (as " + c.name + ")") +
                    " (ΔAICc " + fmt(c.delta_aicc, 3) + ", " + rep.loo_scheme + " RMSE " + fmt(c.loo_rmse) + " kg/s" +
                    (c.unidentified.empty() ? std::string() : ", parameters not identified: " + c.unidentified) +
                    "): " + c.reading;
      }
      rep.summary.push_back("Verdict: ambiguous — " + names + " explain the data about equally (within " +
                            fmt(options.ambiguity_delta_aicc) +
                            " AICc of the best identified one or better, each passing every "
                            "residual check): " +
                            readings + ".");
      rep.summary.push_back("To separate them: " + rep.separating_measurement + ".");
      break;
    }
    case Verdict::unexplained:
      rep.gp = fit_gp_discrepancy(data, base.predicted, rep.speed_group, holdouts, base.loo_rmse);
      rep.what_is_wrong = what_is_wrong(rep, data);
      unexplained_sentences(rep, options);
      break;
  }
}

}  // namespace auger::calib
