#include <algorithm>
#include <chrono>
#include <optional>
#include <cmath>
#include <set>
#include <sstream>
#include <atomic>
#include <thread>

#include "auger/calib/discrepancy_model.hpp"
#include "auger/core/error.hpp"
#include "auger/core/text.hpp"
#include "auger/io/atomic_file.hpp"
#include "auger/io/chart.hpp"
#include "auger/io/csv.hpp"
#include "auger/io/json.hpp"
#include "auger/io/vtk_render.hpp"
#include "auger/pipeline/campaign.hpp"
#include "auger/pipeline/dem_case.hpp"
#include "auger/pipeline/model_evaluators.hpp"
#include "auger/pipeline/models_dir.hpp"
#include "auger/pipeline/stats_report.hpp"
#include "auger/pipeline/study.hpp"
#include "auger/pipeline/study_discrepancy.hpp"
#include "auger/stats/anova.hpp"
#include "auger/stats/distributions.hpp"
#include "auger/stats/optimize.hpp"
#include "auger/stats/screening.hpp"
#include "auger/stats/steepest_path.hpp"
#include "auger/stats/terms.hpp"

namespace auger::pipeline {

namespace fs = std::filesystem;
using io::Json;

namespace {

std::vector<std::string> split_names(const std::string& s) { return split(s, ','); }

/// A data file named by a card: relative, inside the card's directory.
fs::path data_path(const fs::path& card, const std::string& name, const std::string& key) {
  const fs::path rel(name);
  if (rel.empty() || rel.is_absolute())
    throw InputError(card.string(), "'" + key + "' = \"" + name + "\" must be a file name relative to the card's directory",
                     "put the data file beside the card and name it without a directory");
  for (const auto& part : rel)
    if (part == "..")
      throw InputError(card.string(), "'" + key + "' = \"" + name + "\" leaves the card's directory",
                       "put the data file beside the card (no '..' in data paths)");
  return card.parent_path() / rel;
}

struct FactorInfo {
  std::string name, description, unit;
  double low = 0, high = 0;
};

std::vector<FactorInfo> factors_of(const io::CardTable& t) {
  std::vector<FactorInfo> out;
  for (const auto& f : t.array("factor"))
    out.push_back({f.string("name"), f.string("description"), f.string("unit"), f.real("low"), f.real("high")});
  if (out.empty())
    throw InputError(t.source, "[" + t.path + "] lists no factors", "add a [[" + t.path + ".factor]] table per factor");
  return out;
}

std::string label(const FactorInfo& f) { return f.description.empty() ? f.name : f.name + " (" + f.description + ")"; }

/// Decimal places of a printed number ("0.9828" → 4; "18.42" → 2; "<0.0001" → 4).
int printed_decimals(const std::string& s) {
  const auto dot = s.find('.');
  if (dot == std::string::npos) return 0;
  int n = 0;
  for (std::size_t i = dot + 1; i < s.size() && std::isdigit(static_cast<unsigned char>(s[i])); ++i) ++n;
  return n;
}

struct Comparison {
  std::string item, printed;
  double recomputed = 0;
  bool consistent = true;  ///< within half a unit of the printed last digit (what correct rounding gives)
  bool marginal = false;   ///< off by more than half but at most one unit of the last digit (rounding of rounded inputs)
};

/// A printed value is consistent with a recomputed one when they agree within half a unit of the printed last
/// digit; a difference of up to one unit is reported as marginal (not a finding), beyond that as inconsistent.
Comparison compare(const std::string& item, const std::string& printed, double recomputed) {
  Comparison c{item, printed, recomputed, true, false};
  if (printed.empty()) return c;
  const double v = std::stod(printed);
  const double unit = std::pow(10.0, -printed_decimals(printed));
  const double diff = std::abs(v - recomputed);
  c.consistent = diff <= 0.5 * unit + 1e-12;
  c.marginal = !c.consistent && diff <= unit + 1e-12;
  return c;
}

std::string comparisons_markdown(const std::vector<Comparison>& cs) {
  std::ostringstream s;
  s << "| quantity | printed | recomputed | agrees within printed rounding |\n|---|---:|---:|:---:|\n";
  for (const auto& c : cs) {
    if (c.printed.empty()) continue;
    s << "| " << c.item << " | " << c.printed << " | " << fmt(c.recomputed, 5) << " | " << (c.consistent ? "yes" : c.marginal ? "within 1 unit of the last digit" : "**no**")
      << " |\n";
  }
  return s.str();
}

class Report {
 public:
  Report(fs::path dir, bool charts, std::function<void(const std::string&)> progress)
      : dir_(std::move(dir)), charts_(charts), progress_(std::move(progress)) {}
  void text(const std::string& name, const std::string& content) {
    io::write_file_atomic(dir_ / name, content);
    files.push_back(name);
  }
  void json(const std::string& name, const Json& j) { text(name, io::to_json_text(j)); }
  void csv(const std::string& name, const io::CsvWriter& w) { text(name, w.str()); }
  template <class Chart>
  bool chart(const std::string& name, const Chart& c, int w, int h) {
    if (!charts_) return false;
    io::render_png(c, dir_ / name, w, h);
    files.push_back(name);
    return true;
  }
  void say(const std::string& s) const {
    if (progress_) progress_(s);
  }
  bool charts() const { return charts_; }
  std::vector<std::string> files;

 private:
  fs::path dir_;
  bool charts_;
  std::function<void(const std::string&)> progress_;
};

// ------------------------------------------------------------------------------------------------------------
struct ScreeningStage {
  stats::ScreeningResult result;
  std::vector<FactorInfo> factors;
  std::vector<std::string> significant;
};

ScreeningStage run_screening(const io::CardTable& card_root, const fs::path& card_path, Report& rep,
                             std::ostringstream& md, std::vector<std::string>& findings) {
  const auto& c = card_root.table("screening");
  ScreeningStage st;
  st.factors = factors_of(c);
  const auto table = io::read_csv(data_path(card_path, c.string("data"), "screening.data"));
  std::vector<std::string> names;
  std::vector<bool> dummy;
  for (const auto& f : st.factors) {
    names.push_back(f.name);
    dummy.push_back(false);
  }
  for (const auto& d : split_names(c.string("dummies"))) {
    names.push_back(d);
    dummy.push_back(true);
  }
  const Eigen::MatrixXd coded = table.numeric_columns(names);
  const auto yv = table.numeric_column(c.string("response"));
  const Eigen::VectorXd y = Eigen::Map<const Eigen::VectorXd>(yv.data(), static_cast<Eigen::Index>(yv.size()));
  stats::ScreeningOptions opt;
  opt.error = std::count(dummy.begin(), dummy.end(), true) ? stats::ScreeningErrorEstimate::dummy_columns
                                                            : stats::ScreeningErrorEstimate::none;
  st.result = stats::analyse_screening(names, dummy, coded, y, opt, table.source);
  const double alpha = c.real("significance_alpha");
  const auto& r = st.result;

  // Where the printed design departs from the standard construction (sign typos).
  const auto pb = stats::check_plackett_burman(coded);
  // the check numbers the non-centre rows in order; map them back to rows of the data
  std::vector<Eigen::Index> factorial_rows;
  for (Eigen::Index i = 0; i < coded.rows(); ++i)
    if (!(coded.row(i).array() == 0).all()) factorial_rows.push_back(i);
  std::vector<std::string> typo_lines;
  for (const auto& d : pb.deviations) {
    const Eigen::Index row = factorial_rows.at(static_cast<std::size_t>(d.row));
    std::ostringstream l;
    l << "run " << table.rows[static_cast<std::size_t>(row)][0] << ", column "
      << names[static_cast<std::size_t>(d.column)] << ": printed " << d.found << ", the cyclic Plackett–Burman row gives "
      << d.expected;
    typo_lines.push_back(l.str());
  }

  // The same analysis on the design with the deviating cells set to the standard construction.
  std::optional<stats::ScreeningResult> corrected;
  if (!pb.deviations.empty()) {
    Eigen::MatrixXd fixed = coded;
    for (const auto& dv : pb.deviations) fixed(factorial_rows[static_cast<std::size_t>(dv.row)], dv.column) = dv.expected;
    corrected = stats::analyse_screening(names, dummy, fixed, y, opt, table.source + " (typo corrected)");
  }

  // Tables
  io::CsvWriter w({"factor", "description", "dummy", "effect", "coefficient", "sum_of_squares", "contribution_percent",
                   "rank", "t", "p", "significant"});
  Json effects = screening_to_json(r);
  for (std::size_t i = 0; i < r.terms.size(); ++i) {
    const auto& t = r.terms[i];
    const bool sig = !t.dummy && r.tests_available && t.p_value < alpha;
    if (sig) st.significant.push_back(t.name);
    w.row(std::vector<std::string>{t.name, i < st.factors.size() ? st.factors[i].description : "", t.dummy ? "1" : "0",
                                   io::format_double(t.effect), io::format_double(t.coefficient),
                                   io::format_double(t.sum_of_squares), io::format_double(t.contribution_percent),
                                   std::to_string(t.rank), io::format_double(t.t_value), io::format_double(t.p_value),
                                   sig ? "1" : "0"});
  }
  rep.csv("screening_effects.csv", w);
  Json sj = effects;
  sj["significance_alpha"] = alpha;
  sj["significant"] = st.significant;
  sj["design_deviations"] = typo_lines;
  std::vector<std::string> significant_corrected;
  if (corrected) {
    for (const auto& t : corrected->terms)
      if (!t.dummy && corrected->tests_available && t.p_value < alpha) significant_corrected.push_back(t.name);
    sj["typo_corrected"] = screening_to_json(*corrected);
    sj["typo_corrected"]["significant"] = significant_corrected;
  }
  rep.json("screening.json", sj);

  // Pareto chart of |effect| with the two-sided t limit.
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < r.terms.size(); ++i) order.push_back(i);
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return std::abs(r.terms[a].effect) > std::abs(r.terms[b].effect); });
  io::BarChart pareto;
  pareto.title = "Pareto chart of effects on " + c.string("response") + " (screening)";
  pareto.value_label = "|effect| = |mean(+1) - mean(-1)|";
  pareto.highlight_label = "significant (p < " + fmt(alpha, 3) + ")";
  pareto.normal_label = "not significant / dummy";
  for (std::size_t i : order) {
    const auto& t = r.terms[i];
    pareto.categories.push_back(t.dummy ? t.name + " (dummy)" : label(i < st.factors.size() ? st.factors[i] : FactorInfo{t.name, "", "", 0, 0}));
    pareto.values.push_back(std::abs(t.effect));
    pareto.highlight.push_back(!t.dummy && r.tests_available && t.p_value < alpha);
  }
  if (r.tests_available) {
    const double se = r.terms.front().std_error;
    pareto.lines.push_back({stats::t_quantile(1 - alpha / 2, r.error_df) * se,
                            "t limit, alpha = " + fmt(alpha, 3) + " (" + std::to_string(r.error_df) + " df)", false});
    pareto.lines.push_back({stats::t_quantile(0.975, r.error_df) * se, "t limit, alpha = 0.05", false});
  }
  rep.chart("screening_pareto.png", pareto, 1000, 600);

  // Printed Table 4 against the recomputation.
  const auto& printed = c.table("printed");
  std::vector<Comparison> cmp;
  auto add_printed = [&](const char* key, const char* what, auto getter) {
    // printed values are kept as text so that their number of decimals sets the rounding tolerance
    const auto vals = split_names(printed.string(key));
    for (std::size_t i = 0; i < vals.size() && i < st.factors.size(); ++i)
      cmp.push_back(compare(std::string(what) + " " + st.factors[i].name, vals[i], getter(r.terms[i])));
  };
  add_printed("effect", "effect", [](const stats::ScreeningTerm& t) { return t.effect; });
  add_printed("sum_of_squares", "sum of squares", [](const stats::ScreeningTerm& t) { return t.sum_of_squares; });
  add_printed("contribution_percent", "contribution %", [](const stats::ScreeningTerm& t) { return t.contribution_percent; });
  add_printed("rank", "rank", [](const stats::ScreeningTerm& t) { return static_cast<double>(t.rank); });
  for (const auto& x : cmp)
    if (!x.consistent && !x.marginal) findings.push_back("Screening (Table 4): " + x.item + " printed " + x.printed + ", recomputed " + fmt(x.recomputed, 6));
  for (const auto& l : typo_lines) findings.push_back("Screening design (Table 3): " + l);

  md << "## 1. Screening (Plackett–Burman)\n\n"
     << r.n_runs << " runs (" << r.n_factorial << " factorial, " << r.n_centre << " centre), " << st.factors.size()
     << " factors and " << (r.terms.size() - st.factors.size()) << " dummy columns. Effect = mean(+1) − mean(−1) over the factorial runs; "
     << "SS = N·effect²/4; contribution = SS / corrected total SS of all runs. Significance uses the "
     << r.error_source << " as the error estimate; a factor is called significant when p < " << fmt(alpha, 3) << ".\n\n"
     << screening_markdown(r) << "\n";
  md << "Significant factors: " << (st.significant.empty() ? std::string("none") : [&] {
    std::string s;
    for (const auto& n : st.significant) s += (s.empty() ? "" : ", ") + n;
    return s;
  }()) << ".\n\n";
  if (!typo_lines.empty()) {
    md << "The printed design departs from the standard 12-run Plackett–Burman construction:\n\n";
    for (const auto& l : typo_lines) md << "- " << l << "\n";
    md << "\n";
  }
  if (corrected) {
    auto join = [](const std::vector<std::string>& v) {
      std::string out;
      for (const auto& n : v) out += (out.empty() ? "" : ", ") + n;
      return out.empty() ? std::string("none") : out;
    };
    md << "With the deviating cells set to the standard construction, the dummy-column error changes and so do the "
          "tests (the assigned factors' effects do not):\n\n| factor | p (as printed) | p (typo corrected) |\n|---|---:|---:|\n";
    for (std::size_t i = 0; i < st.factors.size(); ++i)
      md << "| " << r.terms[i].name << " | " << fmt_p(r.terms[i].p_value) << " | " << fmt_p(corrected->terms[i].p_value) << " |\n";
    md << "\nSignificant at p < " << fmt(alpha, 3) << ": as printed " << join(st.significant) << "; typo corrected "
       << join(significant_corrected) << ". The study reports B, E and G.\n\n";
    findings.push_back("Screening: with the design as printed only " + join(st.significant) + " reach p < " + fmt(alpha, 3) +
                       " against the dummy-column error; with the sign typo corrected: " + join(significant_corrected) +
                       " (the study reports B, E, G)");
  }
  md << "Printed Table 4 against the recomputation:\n\n" << comparisons_markdown(cmp) << "\n";
  if (rep.charts()) md << "![Pareto chart of effects](screening_pareto.png)\n\n";
  return st;
}

// ------------------------------------------------------------------------------------------------------------
struct PathStage {
  int best_step = 0;
  std::vector<double> best_levels, low_levels, high_levels;
  std::vector<std::string> factor_columns;
};

PathStage run_path(const io::CardTable& root, const fs::path& card_path, const ScreeningStage& scr, Report& rep,
                   std::ostringstream& md, std::vector<std::string>& findings) {
  const auto& c = root.table("path");
  const double target = root.table("study").real("target_mass_flow_kg_s");
  const auto table = io::read_csv(data_path(card_path, c.string("data"), "path.data"));
  PathStage st;
  st.factor_columns = split_names(c.string("factors"));
  const auto steps = table.numeric_column(c.string("step_column"));
  const auto q = table.numeric_column(c.string("response"));
  const Eigen::MatrixXd x = table.numeric_columns(st.factor_columns);
  std::vector<double> printed_err;
  if (!c.string("printed_relative_error").empty()) printed_err = table.numeric_column(c.string("printed_relative_error"));

  io::CsvWriter w([&] {
    std::vector<std::string> h{"step"};
    for (const auto& f : st.factor_columns) h.push_back(f);
    h.insert(h.end(), {"mass_flow_kg_s", "relative_error_percent", "printed_relative_error_percent"});
    return h;
  }());
  Json pts = Json::array();
  std::size_t best = 0;
  std::vector<double> rel(q.size());
  for (std::size_t i = 0; i < q.size(); ++i) {
    rel[i] = 100.0 * std::abs(q[i] - target) / target;
    if (rel[i] < rel[best]) best = i;
    std::vector<double> row{steps[i]};
    for (Eigen::Index j = 0; j < x.cols(); ++j) row.push_back(x(static_cast<Eigen::Index>(i), j));
    row.push_back(q[i]);
    row.push_back(rel[i]);
    row.push_back(i < printed_err.size() ? printed_err[i] : std::nan(""));
    w.row(row);
    if (i < printed_err.size() && std::abs(printed_err[i] - rel[i]) > 0.005 + 1e-9)
      findings.push_back("Steepest ascent (Table 5): step " + fmt(steps[i], 3) + " relative error printed " +
                         fmt(printed_err[i], 4) + " %, recomputed |Q − " + fmt(target, 4) + "|/" + fmt(target, 4) + " = " +
                         fmt(rel[i], 4) + " %");
  }
  rep.csv("steepest_ascent.csv", w);
  st.best_step = static_cast<int>(steps[best]);
  for (Eigen::Index j = 0; j < x.cols(); ++j) {
    st.best_levels.push_back(x(static_cast<Eigen::Index>(best), j));
    st.low_levels.push_back(x(static_cast<Eigen::Index>(best > 0 ? best - 1 : best), j));
    st.high_levels.push_back(x(static_cast<Eigen::Index>(best + 1 < q.size() ? best + 1 : best), j));
  }

  // Is the path proportional to the screening coefficients? Compare step ratios in coded units.
  std::ostringstream prop;
  const auto sf = split_names(c.string("screening_factors"));
  if (sf.size() == st.factor_columns.size() && q.size() >= 2) {
    prop << "| path column | screening factor | coded step per level | screening coefficient (coded) | ratio to first |\n"
            "|---|---|---:|---:|---:|\n";
    std::vector<double> dx, b;
    for (std::size_t j = 0; j < sf.size(); ++j) {
      const auto& term = scr.result.term(sf[j]);
      const FactorInfo* fi = nullptr;
      for (const auto& f : scr.factors)
        if (f.name == sf[j]) fi = &f;
      const double half = fi ? 0.5 * (fi->high - fi->low) : 1.0;
      dx.push_back((x(1, static_cast<Eigen::Index>(j)) - x(0, static_cast<Eigen::Index>(j))) / half);
      b.push_back(term.coefficient);
    }
    for (std::size_t j = 0; j < sf.size(); ++j)
      prop << "| " << st.factor_columns[j] << " | " << sf[j] << " | " << fmt(dx[j], 4) << " | " << fmt(b[j], 4) << " | "
           << fmt(dx[j] / dx[0], 3) << " vs " << fmt(b[j] / b[0], 3) << " |\n";
    bool proportional = true;
    for (std::size_t j = 1; j < sf.size(); ++j)
      proportional = proportional && std::abs(dx[j] / dx[0] - b[j] / b[0]) <= 0.05 * std::abs(b[j] / b[0]);
    const bool sign_ok = [&] {
      for (std::size_t j = 0; j < sf.size(); ++j)
        if ((dx[j] > 0) != (dx[0] > 0)) return false;
      return true;
    }();
    if (!proportional)
      findings.push_back(std::string("Steepest ascent (Table 5): the steps are not proportional to the screening coefficients") +
                         (sign_ok ? "" : "; all factors move in the same direction although the response falls with each of them") +
                         " (the study moves every factor by equal actual increments from the low end).");
  }

  io::XYChart ch{"Steepest ascent: mass flow along the path", "step", "mass flow (kg/s)", {}, {}, false};
  ch.series.push_back({"simulated", steps, q, {}, io::SeriesStyle::LinesPoints});
  ch.lines.push_back({target, "measured target " + fmt(target, 4) + " kg/s", true});
  rep.chart("steepest_ascent.png", ch, 800, 500);

  md << "## 2. Steepest ascent\n\n"
     << "Relative error = |Q − target|/target with target " << fmt(target, 4) << " kg/s. Step " << st.best_step
     << " has the smallest error (" << fmt(rel[best], 3) << " %); it and its neighbours bound the response-surface design.\n\n";
  md << "| step |";
  for (const auto& f : st.factor_columns) md << " " << f << " |";
  md << " mass flow (kg/s) | relative error % (recomputed) | printed |\n|---|";
  for (std::size_t j = 0; j < st.factor_columns.size(); ++j) md << "---:|";
  md << "---:|---:|---:|\n";
  for (std::size_t i = 0; i < q.size(); ++i) {
    md << "| " << fmt(steps[i], 3) << " |";
    for (Eigen::Index j = 0; j < x.cols(); ++j) md << " " << fmt(x(static_cast<Eigen::Index>(i), j), 4) << " |";
    md << " " << fmt(q[i], 4) << " | " << fmt(rel[i], 4) << " | " << (i < printed_err.size() ? fmt(printed_err[i], 4) : "")
       << " |\n";
  }
  md << "\n";
  if (!prop.str().empty()) md << "Path direction against the screening coefficients:\n\n" << prop.str() << "\n";
  if (rep.charts()) md << "![Steepest ascent](steepest_ascent.png)\n\n";
  return st;
}

// ------------------------------------------------------------------------------------------------------------
std::vector<Comparison> printed_fit_comparisons(const io::CardTable& p, const stats::AnovaResult& a, const std::string& which) {
  const auto& f = a.fit;
  std::vector<Comparison> out;
  auto add = [&](const char* key, const char* name, double v) { out.push_back(compare(which + ": " + name, p.string(key), v)); };
  add("r2", "R²", f.r2);
  add("adj_r2", "adjusted R²", f.adj_r2);
  if (f.pred_r2) add("pred_r2", "predicted R²", *f.pred_r2);
  if (f.cv_percent) add("cv_percent", "C.V. %", *f.cv_percent);
  if (f.adeq_precision) add("adeq_precision", "Adeq Precision", *f.adeq_precision);
  if (a.row("Model").f) add("model_f", "Model F", *a.row("Model").f);
  add("model_ss", "Model sum of squares", a.row("Model").ss);
  add("residual_ss", "Residual sum of squares", a.row("Residual").ss);
  if (a.has_pure_error) {
    if (a.row("Lack of Fit").f) add("lack_of_fit_f", "Lack of fit F", *a.row("Lack of Fit").f);
    if (a.row("Lack of Fit").p) add("lack_of_fit_p", "Lack of fit p", *a.row("Lack of Fit").p);
  }
  return out;
}

void anova_csv(Report& rep, const std::string& name, const stats::AnovaResult& a) {
  io::CsvWriter w({"source", "ss", "df", "ms", "f", "p"});
  for (const auto& r : a.rows)
    w.row(std::vector<std::string>{r.source, io::format_double(r.ss), std::to_string(r.df), io::format_double(r.ms),
                                   r.f ? io::format_double(*r.f) : "", r.p ? io::format_double(*r.p) : ""});
  rep.csv(name, w);
}

void surface_charts(Report& rep, const stats::RegressionFit& fit, const std::vector<FactorInfo>& factors,
                    const Eigen::VectorXd& at_coded, double target, const std::string& tag, std::ostringstream& md) {
  const std::size_t k = factors.size();
  for (std::size_t a = 0; a < k; ++a)
    for (std::size_t b = a + 1; b < k; ++b) {
      io::SurfaceChart s;
      const auto& fa = factors[a];
      const auto& fb = factors[b];
      s.title = "Response surface (" + tag + " model), other factors at the optimum; contours include the target " + fmt(target, 4);
      s.x_label = label(fa);
      s.y_label = label(fb);
      s.z_label = fit.response_name;
      const int n = 41;
      for (int i = 0; i < n; ++i) {
        const double c = -1.0 + 2.0 * i / (n - 1);
        s.x.push_back(fa.low + (c + 1) / 2 * (fa.high - fa.low));
        s.y.push_back(fb.low + (c + 1) / 2 * (fb.high - fb.low));
      }
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          Eigen::VectorXd x = at_coded;
          x[static_cast<Eigen::Index>(a)] = -1.0 + 2.0 * i / (n - 1);
          x[static_cast<Eigen::Index>(b)] = -1.0 + 2.0 * j / (n - 1);
          s.z.push_back(fit.predict_coded(x));
        }
      {
        const auto [zmin, zmax] = std::minmax_element(s.z.begin(), s.z.end());
        for (int l = 1; l <= 7; ++l) s.contour_levels.push_back(*zmin + (*zmax - *zmin) * l / 8.0);
        if (target > *zmin && target < *zmax) s.contour_levels.push_back(target);
        std::sort(s.contour_levels.begin(), s.contour_levels.end());
      }
      s.markers.label = "optimum";
      s.markers.x = {fa.low + (at_coded[static_cast<Eigen::Index>(a)] + 1) / 2 * (fa.high - fa.low)};
      s.markers.y = {fb.low + (at_coded[static_cast<Eigen::Index>(b)] + 1) / 2 * (fb.high - fb.low)};
      const std::string name = "surface_" + tag + "_" + fa.name + "_" + fb.name + ".png";
      if (rep.chart(name, s, 900, 700)) md << "![Response surface " << fa.name << "–" << fb.name << "](" << name << ")\n\n";
    }
}

void residual_charts(Report& rep, const stats::RegressionFit& fit, const std::string& tag, std::ostringstream& md) {
  io::XYChart pa{"Predicted vs actual (" + tag + " model)", "actual " + fit.response_name, "predicted " + fit.response_name, {}, {}, true};
  std::vector<double> act(fit.response.data(), fit.response.data() + fit.response.size());
  std::vector<double> pred(fit.fitted.data(), fit.fitted.data() + fit.fitted.size());
  pa.series.push_back({"runs", act, pred, {}, io::SeriesStyle::Points});
  io::XYChart rr{"Residuals vs predicted (" + tag + " model)", "predicted " + fit.response_name, "residual", {}, {}, false};
  std::vector<double> res(fit.residuals.data(), fit.residuals.data() + fit.residuals.size());
  rr.series.push_back({"runs", pred, res, {}, io::SeriesStyle::Points});
  rr.lines.push_back({0.0, "zero", true});
  if (rep.chart("predicted_vs_actual_" + tag + ".png", pa, 650, 650))
    md << "![Predicted vs actual](predicted_vs_actual_" << tag << ".png)\n";
  if (rep.chart("residuals_" + tag + ".png", rr, 800, 500)) md << "![Residuals](residuals_" << tag << ".png)\n\n";
}

void run_response_surface(const io::CardTable& root, const fs::path& card_path, const PathStage& path, Report& rep,
                          std::ostringstream& md, std::vector<std::string>& findings, Json& summary) {
  const auto& c = root.table("response_surface");
  const double target = root.table("study").real("target_mass_flow_kg_s");
  const double confidence = root.table("study").real("confidence");
  const auto factors = factors_of(c);
  const auto table = io::read_csv(data_path(card_path, c.string("data"), "response_surface.data"));
  stats::RegressionData d;
  for (const auto& f : factors) {
    d.factor_names.push_back(f.name);
    d.coding.push_back({f.low, f.high});
  }
  // The data are coded: convert to actual units with the card's levels so that equations come out in actual units.
  const Eigen::MatrixXd coded = table.numeric_columns(d.factor_names);
  d.actual = coded;
  for (Eigen::Index j = 0; j < coded.cols(); ++j)
    d.actual.col(j) = (coded.col(j).array() * d.coding[static_cast<std::size_t>(j)].half_range() +
                       d.coding[static_cast<std::size_t>(j)].centre()).matrix();
  const auto yv = table.numeric_column(c.string("response"));
  d.response = Eigen::Map<const Eigen::VectorXd>(yv.data(), static_cast<Eigen::Index>(yv.size()));
  d.response_name = c.string("response");

  const auto terms = stats::parse_model(c.string("model"), d.factor_names);
  const auto full = stats::fit_regression(d, terms);
  const auto full_anova = stats::anova(full);
  const auto reduced = stats::backward_eliminate(d, terms, c.real("alpha_out"));
  rep.json("rsm_full_fit.json", fit_to_json(full, full_anova));
  Json rj = fit_to_json(reduced.fit, reduced.anova);
  Json steps = Json::array();
  for (const auto& s : reduced.steps) steps.push_back({{"removed", s.removed_term}, {"p", s.p_value}});
  rj["backward_elimination"] = steps;
  rep.json("rsm_reduced_fit.json", rj);
  anova_csv(rep, "anova_full.csv", full_anova);
  anova_csv(rep, "anova_reduced.csv", reduced.anova);

  // Optimisation to the measured target on the reduced model (the study's stated choice) and on the full model.
  stats::OptimizeOptions opt;
  opt.confidence = confidence;
  opt.rule = c.string("solution_rule") == "least-variance" ? stats::SolutionRule::least_prediction_variance
                                                            : stats::SolutionRule::nearest_centre;
  const auto best_reduced = stats::optimize_to_target(reduced.fit, target, opt);
  const auto best_full = stats::optimize_to_target(full, target, opt);
  Json oj{{"reduced_model", optimum_to_json(best_reduced, d.factor_names)}, {"full_model", optimum_to_json(best_full, d.factor_names)}};

  // The printed optimum evaluated in both models.
  const auto& printed = c.table("printed");
  const auto& popt = printed.reals("optimum");
  std::ostringstream popt_md;
  if (popt.size() == factors.size()) {
    const Eigen::VectorXd xa = Eigen::Map<const Eigen::VectorXd>(popt.data(), static_cast<Eigen::Index>(popt.size()));
    const auto pf = stats::predict(full, xa, false, confidence);
    const auto pr = stats::predict(reduced.fit, xa, false, confidence);
    oj["printed_optimum"] = {{"full_model", prediction_to_json(pf, d.factor_names)},
                             {"reduced_model", prediction_to_json(pr, d.factor_names)}};
    popt_md << "The study's optimum (";
    for (std::size_t i = 0; i < factors.size(); ++i) popt_md << (i ? ", " : "") << factors[i].name << " = " << fmt(popt[i], 4);
    popt_md << ") predicts " << fmt(pf.value, 4) << " kg/s in the full model and " << fmt(pr.value, 4)
            << " kg/s in the reduced model (target " << fmt(target, 4) << ").";
    const double vmf = printed.real("verification_mass_flow_kg_s");
    if (vmf > 0) {
      const bool in_pi = vmf >= pr.pi_low && vmf <= pr.pi_high;
      popt_md << " Its verification run gave " << fmt(vmf, 4) << " kg/s (error " << fmt(100 * (vmf - target) / target, 3)
              << " % against the target), " << (in_pi ? "inside" : "outside") << " the reduced model's "
              << static_cast<int>(std::lround(100 * confidence)) << " % prediction interval [" << fmt(pr.pi_low, 4) << ", "
              << fmt(pr.pi_high, 4) << "].";
    }
    popt_md << "\n";
    if (std::abs(pf.value - target) < std::abs(pr.value - target))
      findings.push_back("Optimum (§4.1): the printed optimum hits the target in the full model (ŷ = " + fmt(pf.value, 4) +
                         ") better than in the reduced model the text says was optimised (ŷ = " + fmt(pr.value, 4) + ")");
  }
  rep.json("optimum.json", oj);

  // Printed statistics against the recomputation.
  auto cmp_full = printed_fit_comparisons(printed.table("full"), full_anova, "full model (Table 7)");
  auto cmp_red = printed_fit_comparisons(printed.table("reduced"), reduced.anova, "reduced model (Table 8)");
  for (const auto* set : {&cmp_full, &cmp_red})
    for (const auto& x : *set)
      if (!x.printed.empty() && !x.consistent && !x.marginal)
        findings.push_back("Response surface, " + x.item + ": printed " + x.printed + ", recomputed " + fmt(x.recomputed, 6));

  // Design levels against the steepest-ascent neighbours.
  std::ostringstream lv;
  lv << "| factor | coded −1 | 0 | +1 |\n|---|---:|---:|---:|\n";
  for (const auto& f : factors) lv << "| " << label(f) << " | " << fmt(f.low, 4) << " | " << fmt(0.5 * (f.low + f.high), 4) << " | " << fmt(f.high, 4) << " |\n";

  md << "## 3. Response surface (Box–Behnken)\n\n" << table.n_rows() << " runs. Factor levels (actual units) from the steepest-ascent steps "
     << (path.best_step - 1) << ", " << path.best_step << " and " << (path.best_step + 1) << ":\n\n" << lv.str() << "\n"
     << "### Full model (" << c.string("model") << ")\n\n" << coefficients_markdown(full) << "\n" << anova_markdown(full_anova) << "\n"
     << fit_statistics_markdown(full_anova.fit) << "\nCoded: `" << full.equation(false) << "`\n\nActual: `" << full.equation(true)
     << "`\n\n" << comparisons_markdown(cmp_full) << "\n";
  md << "### Reduced model (hierarchical backward elimination, alpha-out " << fmt(c.real("alpha_out"), 3) << ")\n\nRemoved:";
  for (const auto& s : reduced.steps) md << " " << s.removed_term << " (p = " << fmt_p(s.p_value) << ")";
  md << ".\n\n" << coefficients_markdown(reduced.fit) << "\n" << anova_markdown(reduced.anova) << "\n"
     << fit_statistics_markdown(reduced.anova.fit) << "\nCoded: `" << reduced.fit.equation(false) << "`\n\nActual: `"
     << reduced.fit.equation(true) << "`\n\n" << comparisons_markdown(cmp_red) << "\n";
  residual_charts(rep, reduced.fit, "reduced", md);
  md << "## 4. Optimum for the measured target\n\nReduced model:\n\n" << optimum_markdown(best_reduced, d.factor_names)
     << "\nFull model:\n\n" << optimum_markdown(best_full, d.factor_names) << "\n" << popt_md.str() << "\n";
  surface_charts(rep, reduced.fit, factors, best_reduced.coded, target, "reduced", md);

  summary["response_surface"] = {{"full", {{"r2", full_anova.fit.r2}, {"adj_r2", full_anova.fit.adj_r2},
                                           {"pred_r2", full_anova.fit.pred_r2 ? Json(*full_anova.fit.pred_r2) : Json()},
                                           {"adeq_precision", full_anova.fit.adeq_precision ? Json(*full_anova.fit.adeq_precision) : Json()}}},
                                 {"reduced_terms", reduced.fit.term_names},
                                 {"reduced", {{"r2", reduced.anova.fit.r2}, {"adj_r2", reduced.anova.fit.adj_r2},
                                              {"pred_r2", reduced.anova.fit.pred_r2 ? Json(*reduced.anova.fit.pred_r2) : Json()}}},
                                 {"optimum", oj}};
}

}  // namespace

StudyOutcome run_study(const StudyOptions& options) {
  const auto root = io::load_card(options.card, study_card_spec());
  io::ensure_writable_directory(options.out_dir);
  if (options.charts && !io::chart_renderer_available())
    throw IoError("charts need gnuplot, which is not installed (fix: apt-get install gnuplot-nox, or pass --no-charts)");
  Report rep(options.out_dir, options.charts, options.progress);
  std::ostringstream md;
  std::vector<std::string> findings;
  Json summary;
  const auto& st = root.table("study");
  md << "# " << st.string("title") << "\n\n";
  if (!st.string("source").empty()) md << "Source: " << st.string("source") << "\n\n";
  md << "Measured target: " << fmt(st.real("target_mass_flow_kg_s"), 4) << " kg/s at " << fmt(st.real("target_speed_rpm"), 4)
     << " r/min; bulk density " << fmt(st.real("bulk_density_kg_m3"), 6) << " kg/m³. Card: `" << options.card.filename().string()
     << "`. Every table below is recomputed from the study's data; printed values are set beside the recomputed ones.\n\n";

  rep.say("study: screening analysis");
  const auto scr = run_screening(root, options.card, rep, md, findings);
  rep.say("study: steepest ascent");
  const auto path = run_path(root, options.card, scr, rep, md, findings);
  rep.say("study: response surface, ANOVA, backward elimination, optimisation");
  std::ostringstream rs;
  run_response_surface(root, options.card, path, rep, rs, findings, summary);
  md << rs.str();

  md << "## 5. Where the printed study and the recomputation disagree\n\n";
  if (findings.empty()) md << "No discrepancies found.\n";
  for (const auto& f : findings) md << "- " << f << "\n";
  md << "\nThe full list with explanations is in docs/reference-study-errata.md.\n";
  summary["title"] = st.string("title");
  summary["significant_factors"] = scr.significant;
  summary["best_path_step"] = path.best_step;
  summary["findings"] = findings;
  rep.json("study.json", summary);
  rep.text("summary.md", md.str());
  rep.say("study: report written to " + options.out_dir.string() + " (" + std::to_string(rep.files.size()) + " files)");
  return {rep.files, findings};
}

}  // namespace auger::pipeline

// ================================================================================================================
// The main job: the study's calibration with live models (study.hpp, run_calibration_study).
// ================================================================================================================

namespace auger::pipeline {

namespace {

/// The predicted flow at the optimum and its prediction interval (basis "surrogate", "response_surface", or ""
/// for none).
struct PredictionBand {
  double value = 0, low = 0, high = 0;
  double calibration_sd_kg_s = 0, residual_sd_kg_s = 0;
  int degrees_of_freedom = 0;
  std::string basis;
};

/// A models-directory path as "cases/x.toml" (no machine path in the report); other paths as given.
std::string model_relative(const fs::path& p) {
  std::error_code ec;
  const fs::path rel = fs::relative(fs::weakly_canonical(p, ec), fs::weakly_canonical(models_dir(), ec), ec);
  if (!ec && !rel.empty() && *rel.begin() != "..") return rel.generic_string();
  return p.generic_string();
}

Json number_map(const std::map<std::string, double>& m) {
  Json j = Json::object();
  for (const auto& [k, v] : m) j[k] = io::json_number(v);
  return j;
}

}  // namespace

CalibrationStudyOutcome run_calibration_study(const CalibrationStudyOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  auto say = [&](const std::string& s) {
    if (options.progress) options.progress("study: " + s);
  };
  if (options.backend != "reduced" && options.backend != "dem")
    throw InputError("auger study --backend", "backend '" + options.backend + "' is not reduced or dem", "use --backend reduced or --backend dem");
  if (options.out_dir.empty()) throw InputError("auger study", "no report directory", "pass --out DIR");
  io::ensure_writable_directory(options.out_dir);
  const bool charts = options.charts && io::chart_renderer_available();
  CalibrationStudyOutcome out;
  std::ostringstream md;
  Json summary;

  // ---- inputs ----------------------------------------------------------------------------------------------------
  const fs::path campaign_path = options.campaign_card.empty() ? models_dir() / "campaigns" / "wheat_flour_study.toml" : options.campaign_card;
  CampaignCard card = load_campaign_card(campaign_path);
  // The DEM case: --case, else tiny_periodic in quick mode, else the campaign card's [dem] case (the default card's
  // is the flood-fed slice study_flood_slice.toml, the one its reduced card was calibrated on), else study_periodic.
  const fs::path case_path = !options.dem_case.empty() ? options.dem_case
                             : options.quick         ? models_dir() / "cases" / "tiny_periodic.toml"
                             : !card.dem_case.empty() ? card.dem_case
                                                      : models_dir() / "cases" / "study_periodic.toml";
  if (!fs::exists(case_path))
    throw InputError("auger study", "DEM case '" + case_path.string() + "' does not exist", "pass an existing case card with --case");
  card.dem_case = case_path;
  // The verification and the DEM sweep: the card's [verification] case (the system that was measured: the
  // hopper-fed full conveyor), unless --case or --quick names one case for everything.
  const fs::path verification_case_path =
      options.dem_case.empty() && !options.quick && !card.verification_case.empty() ? card.verification_case : case_path;
  if (!fs::exists(verification_case_path))
    throw InputError(campaign_path.string() + ": [verification] case", "case card '" + verification_case_path.string() + "' does not exist",
                     "name an existing case card, e.g. \"../cases/study_full.toml\"");
  std::vector<double> dem_speeds = options.dem_sweep_rpm;
  if (dem_speeds.empty()) dem_speeds = options.quick ? std::vector<double>{100, 140} : card.sweep_speeds_rpm;
  const double target = card.target_mass_flow_kg_s, target_rpm = card.target_speed_rpm;
  out.measured_kg_s = target;
  out.measured_rpm = target_rpm;
  const DemCase base_case = load_dem_case(case_path);
  md << "# Wheat-flour screw conveyor: the reference study's calibration with live models\n\n"
     << "Measured: " << fmt(target, 4) << " kg/s at " << fmt(target_rpm, 4) << " r/min, bulk density " << fmt(card.bulk_density_kg_m3, 5)
     << " kg/m³. DEM case: `" << case_path.filename().string() << "` (" << (base_case.conveyor.mode == dem::ConveyorMode::periodic ? "periodic slice" : "full conveyor")
     << "). Design points on the **" << options.backend << "** backend" << (options.quick ? " (quick mode: tiny test cases, not a calibration)" : "")
     << ".\n\n";

  // ---- (1) bulk density ---------------------------------------------------------------------------------------
  say("bulk density: fill-and-scrape search of the particle density (" + case_path.filename().string() + ")");
  dem::DensitySearchOptions dso;
  dso.target_bulk_density_kg_m3 = card.bulk_density_kg_m3;
  dso.relative_tolerance = base_case.density_tolerance;
  dso.seeds = base_case.density_seeds;
  dso.progress = [&](const std::string& s) { say("bulk density: " + s); };
  PrefixedProgressSink density_stages(options.progress_sink, "bulk density");
  if (options.progress_sink != nullptr) dso.progress_sink = &density_stages;
  const auto dens = dem::search_particle_density(base_case.density, dso);
  out.particle_density_kg_m3 = dens.particle_density_kg_m3;
  {
    const auto dj = density_search_json(base_case, dens, card.bulk_density_kg_m3);
    io::write_json(options.out_dir / "bulk_density.json", dj);
    out.files.push_back("bulk_density.json");
  }
  md << "## 1. Bulk density (DEM fill-and-scrape)\n\nParticle density " << fmt(dens.particle_density_kg_m3, 5) << " ± "
     << fmt(dens.standard_error_kg_m3, 3) << " kg/m³ gives a simulated bulk density " << fmt(dens.bulk_density_kg_m3, 5)
     << " kg/m³ (target " << fmt(card.bulk_density_kg_m3, 5) << ", relative error " << fmt(100 * dens.relative_error, 3) << " %, "
     << (dens.converged ? "converged" : "**not converged**") << ", " << dens.evaluations << " fill tests; packing fraction "
     << fmt(dens.packing_fraction_mean, 4) << " ± " << fmt(dens.packing_fraction_sd, 3) << "). Used for every DEM run below (bulk_density.json).\n\n";
  if (!dens.converged) out.notes.push_back("bulk density search did not reach its tolerance; the closest particle density is used");

  // ---- (2) campaign ---------------------------------------------------------------------------------------------
  card.backend = options.backend;
  std::unique_ptr<Evaluator> evaluator;
  try {
    evaluator = make_evaluator(card);
  } catch (const InputError& e) {
    if (options.backend != "reduced" || !options.campaign_card.empty()) throw;
    const std::string note = std::string("the reduced-model card with contact-parameter inputs is not usable (") + e.what() +
                             "): the campaign calibrates the reduced model's own parameters instead (reduced_demo.toml), and the DEM "
                             "verification and sweep runs use the case's own contact parameters — this is not a calibration of the DEM";
    say("NOTE: " + note);
    out.notes.push_back(note);
    const fs::path fallback = models_dir() / "campaigns" / "reduced_demo.toml";
    card = load_campaign_card(fallback);
    card.dem_case = case_path;
    evaluator = make_evaluator(card);
  }
  if (auto* d = dynamic_cast<DemEvaluator*>(evaluator.get())) d->set_progress({});
  // every DEM run of a dem-backend campaign uses the calibrated particle density
  if (options.backend == "dem") {
    bool have = false;
    for (auto& [n, v] : card.fixed)
      if (n == "particle_density_kg_m3") v = dens.particle_density_kg_m3, have = true;
    if (!have) card.fixed.emplace_back("particle_density_kg_m3", dens.particle_density_kg_m3);
    // the design points run on the system that is verified (the [verification] case), each as long as a sweep point
    CampaignCard design_card = card;
    design_card.dem_case = verification_case_path;
    evaluator = make_evaluator(design_card);
    if (auto* d = dynamic_cast<DemEvaluator*>(evaluator.get())) {
      d->set_progress({});
      if (!options.quick && options.dem_case.empty()) d->set_run_length(card.sweep_run_length);
      d->set_threads(std::max(1, static_cast<int>(std::thread::hardware_concurrency()) / std::max(1, options.jobs)));
    }
  }
  say("campaign (" + card.backend + " backend): screening, steepest path, response surface, optimum");
  CampaignOptions co;
  co.out_dir = options.out_dir / "campaign";
  co.cache_dir = options.out_dir / "cache";
  co.jobs = options.jobs;
  co.charts = charts;
  co.progress = [&](const std::string& s) { say(s); };
  co.progress_sink = options.progress_sink;
  const CampaignOutcome camp = run_campaign(card, *evaluator, co);
  for (const auto& f : camp.files) out.files.push_back("campaign/" + f);
  for (std::size_t i = 0; i < camp.rs_factors.size(); ++i) out.optimum[camp.rs_factors[i].name] = camp.optimum.actual(static_cast<Eigen::Index>(i));
  md << "## 2. Campaign: screening → steepest path → Box–Behnken → optimum (" << card.backend << " backend)\n\n"
     << "Card `" << card.source.filename().string() << "`; full report: [campaign/summary.md](campaign/summary.md). Selected factors: ";
  for (std::size_t i = 0; i < camp.selected.size(); ++i) md << (i ? ", " : "") << camp.selected[i];
  md << ". Optimum:";
  for (const auto& [k, v] : out.optimum) md << " " << k << " = " << fmt(v, 5) << ";";
  // The prediction interval at the optimum. A deterministic surrogate that the response surface reproduces without
  // residual gives the surface a zero-width interval: that is no prediction interval. The honest one comes from the
  // surrogate itself: its closures' fitted covariance (delta method) and the scatter of a DEM run about it (the fit's
  // residual sd), from the card's [uncertainty]: PI = ŷ ± t(dof) √(sd_cal² + sd_res²).
  PredictionBand band;
  band.value = camp.optimum.prediction.value;
  if (const auto* red = dynamic_cast<const ReducedEvaluator*>(evaluator.get())) {
    EvaluationInput in;
    in.case_id = card.case_id();
    in.parameters = camp.calibrated;
    in.speed_rpm = target_rpm;
    if (const auto u = red->flow_uncertainty(in); u && u->degrees_of_freedom > 0) {
      const double t = stats::t_quantile(0.5 * (1.0 + card.confidence), u->degrees_of_freedom);
      const double half = t * std::hypot(u->calibration_sd_kg_s, u->residual_sd_kg_s);
      band = {u->flow_kg_s, u->flow_kg_s - half, u->flow_kg_s + half, u->calibration_sd_kg_s, u->residual_sd_kg_s,
              u->degrees_of_freedom, "surrogate"};
    }
  }
  if (band.basis.empty() && camp.optimum.prediction.pi_high - camp.optimum.prediction.pi_low >
                                1e-9 * std::max(1.0, std::abs(camp.optimum.prediction.value))) {
    band.low = camp.optimum.prediction.pi_low;
    band.high = camp.optimum.prediction.pi_high;
    band.basis = "response_surface";
  }
  const bool pi_has_width = !band.basis.empty();
  md << " predicted " << fmt(band.value, 5) << " kg/s";
  if (band.basis == "surrogate") {
    md << ", " << fmt(100 * card.confidence, 3) << " % PI [" << fmt(band.low, 5) << ", " << fmt(band.high, 5)
       << "] kg/s for a DEM run there: the surrogate's calibration uncertainty (sd " << fmt(band.calibration_sd_kg_s, 3)
       << " kg/s, its closures' covariance) and the scatter of a DEM run about it (sd " << fmt(band.residual_sd_kg_s, 3)
       << " kg/s, the fit's residual), t with " << band.degrees_of_freedom << " degrees of freedom.\n\n";
  } else if (pi_has_width) {
    md << ", " << fmt(100 * card.confidence, 3) << " % PI [" << fmt(band.low, 5) << ", " << fmt(band.high, 5)
       << "] kg/s (the response surface's).\n\n";
  } else {
    md << "; no prediction interval: the surrogate card carries no fit uncertainty and the response surface reproduces "
          "it without residual (zero width).\n\n";
    out.notes.push_back("no prediction interval at the optimum: the surrogate card has no [uncertainty] and the "
                        "response surface has no residual error");
  }
  if (charts)
    md << "![Pareto chart of effects](campaign/screening_pareto.png)\n\n![Steepest path](campaign/steepest_path.png)\n\n"
       << "![Response surface](campaign/response_surface_contour.png)\n\n";

  // ---- (3) verification on the DEM ------------------------------------------------------------------------------
  std::map<std::string, double> dem_point;  // what the DEM runs get: the calibrated values it has inputs for
  {
    const auto names = dem_parameter_names();
    std::vector<std::string> dropped;
    // A case without cohesion (Hertz normal law, e.g. --quick's tiny test spheres) has no input for the surface energy.
    const bool cohesive_case = base_case.conveyor.contacts.model.normal == dem::NormalLaw::jkr;
    for (const auto& [k, v] : camp.calibrated)
      if (std::find(names.begin(), names.end(), k) != names.end() && (cohesive_case || k != "jkr_surface_energy")) dem_point[k] = v;
      else dropped.push_back(k);
    dem_point["particle_density_kg_m3"] = dens.particle_density_kg_m3;
    if (!dropped.empty())
      out.notes.push_back("the DEM has no input for " + std::to_string(dropped.size()) + " calibrated parameter(s) (" + [&] {
        std::string s;
        for (const auto& d : dropped) s += (s.empty() ? "" : ", ") + d;
        return s;
      }() + "): the DEM runs use the case's own values for them");
  }
  EvaluationInput vin;
  vin.case_id = card.case_id();
  vin.parameters = dem_point;
  vin.speed_rpm = target_rpm;
  vin.seed = mix_seed(card.seed ^ 0x5665726966ULL);
  // The verification and the DEM sweep run on the verification case (the hopper-fed full conveyor of the card's
  // [verification] case; --case or --quick: that case), all at once: one pool of runs, the verification first
  // (the longest), one run per core (more threads per run only when there are more cores than runs).
  DemEvaluator verify_ev(verification_case_path, {}, {card.dem_cohesion_scaling, card.dem_original_radius_m});
  DemEvaluator sweep_ev(verification_case_path, {}, {card.dem_cohesion_scaling, card.dem_original_radius_m});
  if (!options.quick && options.dem_case.empty()) {
    verify_ev.set_run_length(card.verification_run_length);
    sweep_ev.set_run_length(card.sweep_run_length);
  }
  std::vector<EvaluationInput> sweep_inputs;
  std::vector<std::size_t> sweep_index;  // sweep point of each sweep run
  std::size_t verification_sweep_index = dem_speeds.size();  // the sweep point that is the verification run
  for (std::size_t i = 0; i < dem_speeds.size(); ++i) {
    if (dem_speeds[i] == target_rpm) {
      verification_sweep_index = i;
      continue;
    }
    EvaluationInput in = vin;
    in.speed_rpm = dem_speeds[i];
    in.seed = mix_seed(vin.seed + i + 1);
    sweep_inputs.push_back(in);
    sweep_index.push_back(i);
  }
  const int cores = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  const std::size_t tasks = 1 + sweep_inputs.size();
  const int workers = std::max(1, std::min(cores, static_cast<int>(tasks)));
  const int threads_per_run = std::max(1, cores / workers);
  sweep_ev.set_threads(threads_per_run);
  DemCase vcase = verify_ev.case_for(vin);
  // The VTK series of the verification animates its last two revolutions: 12 frames per revolution (output every
  // 1/12 revolution from then on; the output cadence changes no physics, only when frames and checks happen).
  const double revolution_s = 60.0 / std::abs(target_rpm);
  const bool dense_vtk = options.vtk_every > 0 && !options.quick && vcase.conveyor.duration_s > 2 * revolution_s;
  if (dense_vtk)
    vcase.conveyor.output_interval_s =
        std::max(vcase.conveyor.sample_interval_s, std::min(vcase.conveyor.output_interval_s, revolution_s / 12.0));
  say("verification: DEM run at the optimum, " + fmt(target_rpm, 4) + " r/min (" +
      verification_case_path.filename().string() +
      (verify_ev.run_length().active()
           ? ", " + fmt(vcase.conveyor.duration_s, 4) + " s = " + fmt(verify_ev.run_length().warmup_revolutions, 3) +
                 " + " + fmt(verify_ev.run_length().steady_revolutions, 3) + " revolutions" +
                 (verify_ev.run_length().max_revolutions > 0
                      ? ", extended up to " + fmt(verify_ev.run_length().max_revolutions, 3) +
                            " when the cut leaves fewer steady ones"
                      : std::string())
           : std::string()) +
      "); speed sweep: DEM at " + std::to_string(sweep_inputs.size()) + " more speeds; " + std::to_string(workers) +
      " run(s) at a time, " + std::to_string(threads_per_run) + " thread(s) each");
  DemRunOptions vro;
  vro.out_dir = options.out_dir / "verification";
  vro.vtk_every = dense_vtk ? 1 : options.vtk_every;
  vro.vtk_start_s = dense_vtk ? vcase.conveyor.duration_s - 2 * revolution_s : 0.0;
  vro.threads = threads_per_run;
  vro.progress = [&](const std::string& s) { say("verification: " + s); };
  PrefixedProgressSink verification_stages(options.progress_sink, "verification");
  if (options.progress_sink != nullptr) vro.progress_sink = &verification_stages;
  RunnerOptions sweep_ro;
  sweep_ro.cache_dir = options.out_dir / "cache";
  sweep_ro.progress = [&](const std::string& s) { say(s); };
  sweep_ro.progress_sink = options.progress_sink;
  DemRunOutcome vrun;
  std::vector<RunRecord> sweep_records(sweep_inputs.size());
  std::vector<std::exception_ptr> errors(tasks);
  std::atomic<std::size_t> next_task{0};
  auto worker = [&] {
    for (std::size_t t = next_task++; t < tasks; t = next_task++) {
      try {
        if (t == 0) {
          vrun = run_dem_case(vcase, vro);
        } else {
          Runner runner(sweep_ev, sweep_ro);  // one point: its cache entry, its retries
          sweep_records[t - 1] = runner.run({sweep_inputs[t - 1]}, "speed sweep (DEM, " + fmt(sweep_inputs[t - 1].speed_rpm, 4) + " r/min)").front();
        }
      } catch (...) {
        errors[t] = std::current_exception();
      }
    }
  };
  {
    std::vector<std::thread> pool;
    for (int w = 1; w < workers; ++w) pool.emplace_back(worker);
    worker();
    for (auto& th : pool) th.join();
  }
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  // ---- (4) speed sweep: the DEM runs ---------------------------------------------------------------------------
  std::vector<double> dem_flow(dem_speeds.size(), std::nan("")), dem_ci(dem_speeds.size(), std::nan(""));
  std::vector<double> dem_revolutions(dem_speeds.size(), std::nan(""));
  for (std::size_t r = 0; r < sweep_records.size(); ++r) {
    const std::size_t i = sweep_index[r];
    if (!sweep_records[r].result.ok()) {
      out.notes.push_back("DEM sweep point " + fmt(dem_speeds[i], 4) + " r/min failed: " + sweep_records[r].result.reason);
      continue;
    }
    dem_flow[i] = sweep_records[r].result.mass_flow_kg_s;
    const auto rj = Json::parse(sweep_records[r].result.record_json);
    dem_ci[i] = rj.at("columns").at("mass_flow_ci_kg_s").is_number() ? rj.at("columns").at("mass_flow_ci_kg_s").get<double>() : std::nan("");
    if (const auto& ss = rj.at("steady_state");
        ss.contains("steady_revolutions") && ss.at("steady_revolutions").is_number())
      dem_revolutions[i] = ss.at("steady_revolutions").get<double>();  // a record of an older cache entry has none
  }
  for (const auto& f : vrun.files) out.files.push_back(fs::relative(f, options.out_dir).string());
  out.dem_kg_s = vrun.result.mass_flow_kg_s;
  out.ci95_kg_s = vrun.result.mass_flow_ci_kg_s;
  out.relative_error = (out.dem_kg_s - target) / target;
  const bool full_mode = vcase.conveyor.mode == dem::ConveyorMode::full;
  // steady revolutions after the truncation: whole cycles (full conveyor) or the steady span in revolutions (slice)
  const double verification_revolutions = steady_revolutions(vrun.result);
  if (verification_sweep_index < dem_speeds.size()) {
    dem_flow[verification_sweep_index] = out.dem_kg_s;
    dem_ci[verification_sweep_index] = out.ci95_kg_s;
    dem_revolutions[verification_sweep_index] = verification_revolutions;
  }
  const bool past_half = 2 * vrun.result.mass_flow.warmup_samples > vrun.result.samples.size();
  const bool steady = vrun.result.mass_flow.enough_data && !past_half;
  if (past_half)
    out.notes.push_back(
        "the verification run reached no clear steady state (the MSER truncation is past half the run); its mean is "
        "reported as is");
  else if (!vrun.result.mass_flow.enough_data)
    out.notes.push_back("the verification run has fewer steady batches after its truncation (" +
                        std::to_string(vrun.result.mass_flow.estimate.batches) + ") than it asked for (" +
                        std::to_string(vcase.conveyor.batches) + "): its interval rests on fewer revolutions");
  if (verify_ev.run_length().active() && verification_revolutions + 1e-9 < verify_ev.run_length().steady_revolutions)
    out.notes.push_back(
        "the verification run has " + fmt(verification_revolutions, 3) +
        " steady revolutions after its truncation, fewer than the " +
        fmt(verify_ev.run_length().steady_revolutions, 3) + " asked for ([verification] steady_revolutions), after " +
        fmt(vrun.result.simulated_time_s / revolution_s, 3) + " revolutions in all" +
        (verify_ev.run_length().max_revolutions > 0
             ? " ([verification] max_revolutions = " + fmt(verify_ev.run_length().max_revolutions, 3) + ")"
             : std::string(" (no extension: [verification] max_revolutions = 0)")));
  md << "## 3. Verification: DEM at the optimum\n\n"
     << (full_mode ? "The hopper-fed full conveyor"
                   : "The periodic slice (a proxy of the hopper-fed conveyor, not the measured system)")
     << " `" << verification_case_path.filename().string() << "`"
     << (vcase.conveyor.prefill_fill_level > 0 ? ", pre-filled," : "")
     << " at the calibrated point: " << fmt(vrun.result.simulated_time_s, 4) << " s simulated"
     << (vrun.result.extensions > 0
             ? " (" + fmt(vcase.conveyor.duration_s, 4) + " s planned, extended " +
                   std::to_string(vrun.result.extensions) + " time(s) because the truncation left fewer than " +
                   fmt(verify_ev.run_length().steady_revolutions, 3) + " steady revolutions)"
             : std::string())
     << ", " << fmt(verification_revolutions, 3) << " revolutions of steady flow after the truncation at "
     << fmt(vrun.result.steady_start_s, 3) << " s. Mass flow " << fmt(out.dem_kg_s, 5) << " ± " << fmt(out.ci95_kg_s, 3)
     << " kg/s (batch means of " << vrun.result.mass_flow.estimate.batches << " batches, "
     << fmt(100 * vcase.conveyor.confidence, 3) << " % CI, " << fmt(100 * out.ci95_kg_s / std::abs(out.dem_kg_s), 3)
     << " % of the flow) against the measured " << fmt(target, 4) << " kg/s: relative error "
     << fmt(100 * out.relative_error, 3) << " % (" << (std::abs(out.relative_error) <= 0.02 ? "within" : "**outside**")
     << " the 2 % acceptance band). The reduced model predicted " << fmt(band.value, 5) << " kg/s"
     << (pi_has_width ? std::string(out.dem_kg_s >= band.low && out.dem_kg_s <= band.high
                                        ? " (the DEM run lies inside its PI)"
                                        : " (the DEM run lies **outside** its PI)")
                      : std::string())
     << ". Run files and the VTK series: `verification/` (conveyor.pvd).\n\n";
  if (options.vtk_every > 0) {
    try {
      io::RunSnapshotOptions sno;
      sno.title = "Verification run at the optimum, " + fmt(target_rpm, 4) + " r/min (colour: axial velocity, m/s)";
      const auto info = io::render_run_snapshot(options.out_dir / "verification", options.out_dir / "verification_snapshot.png", sno);
      out.files.push_back("verification_snapshot.png");
      md << "![Snapshot of the verification run](verification_snapshot.png)\n\nSnapshot: frame " << info.frame.index << ", "
         << info.particles << " particles, colour range " << fmt(info.velocity_min_m_s, 3) << " … "
         << fmt(info.velocity_max_m_s, 3) << " m/s.\n\n";
    } catch (const Error& e) {
      out.notes.push_back(std::string("no snapshot of the verification run: ") + e.what());
    }
  }
  if (charts) {
    io::XYChart vc{"Verification at the optimum (" + fmt(target_rpm, 4) + " r/min)", "", "mass flow (kg/s)", {}, {}, false};
    vc.series.push_back({"DEM at the optimum (95 % CI)", {1.0}, {out.dem_kg_s}, {out.ci95_kg_s}, io::SeriesStyle::ErrorBars});
    if (pi_has_width) {
      vc.series.push_back({"reduced-model prediction (95 % PI)", {2.0}, {band.value}, {0.5 * (band.high - band.low)}, io::SeriesStyle::ErrorBars});
    } else {
      vc.series.push_back({"reduced-model prediction (no PI)", {2.0}, {band.value}, {}, io::SeriesStyle::Points});
    }
    vc.lines.push_back({target, "measured " + fmt(target, 4) + " kg/s", true});
    io::render_png(vc, options.out_dir / "verification.png", 700, 500);
    out.files.push_back("verification.png");
    md << "![Verification](verification.png)\n\n";
  }

  // the reduced model at the calibrated point (the campaign's own evaluator when it is the reduced one)
  std::unique_ptr<Evaluator> reduced_ev;
  if (card.backend == "reduced") {
    reduced_ev = make_evaluator(card);
  }
  auto reduced_at = [&](double rpm) {
    if (!reduced_ev) return std::nan("");
    EvaluationInput in;
    in.case_id = card.case_id();
    in.parameters = camp.calibrated;
    in.speed_rpm = rpm;
    const auto r = reduced_ev->evaluate(in);
    return r.ok() ? r.mass_flow_kg_s : std::nan("");
  };
  std::vector<double> red_speeds = options.reduced_sweep_rpm;
  for (double v : dem_speeds)
    if (std::find(red_speeds.begin(), red_speeds.end(), v) == red_speeds.end()) red_speeds.push_back(v);
  std::sort(red_speeds.begin(), red_speeds.end());
  std::vector<double> red_flow;
  red_flow.reserve(red_speeds.size());
  for (double v : red_speeds) red_flow.push_back(reduced_at(v));
  {
    io::CsvWriter w({"rpm", "dem_kg_s", "dem_ci95_kg_s", "dem_steady_revolutions", "reduced_kg_s", "reduced_error_percent"});
    Json sj = Json::array();
    md << "## 4. Speed sweep\n\nDEM on `" << verification_case_path.filename().string() << "` at " << dem_speeds.size()
       << " speeds (the one at " << fmt(target_rpm, 4) << " r/min is the verification run), the reduced model at every "
       << "speed of the chart.\n\n| speed (r/min) | DEM (kg/s) | DEM 95 % CI | steady revolutions | reduced (kg/s) | reduced − DEM (%) |\n"
       << "|---:|---:|---:|---:|---:|---:|\n";
    for (std::size_t i = 0; i < dem_speeds.size(); ++i) {
      const double r = reduced_at(dem_speeds[i]);
      const double e = 100 * (r - dem_flow[i]) / dem_flow[i];
      const auto opt = [](double v) { return std::isnan(v) ? std::string() : io::format_double(v); };
      w.row(std::vector<std::string>{io::format_double(dem_speeds[i]), opt(dem_flow[i]), opt(dem_ci[i]), opt(dem_revolutions[i]), opt(r), opt(e)});
      sj.push_back({{"rpm", dem_speeds[i]}, {"dem_kg_s", io::json_number(dem_flow[i])}, {"dem_ci95_kg_s", io::json_number(dem_ci[i])},
                    {"dem_steady_revolutions", io::json_number(dem_revolutions[i])}, {"reduced_kg_s", io::json_number(r)}});
      md << "| " << fmt(dem_speeds[i], 4) << " | " << (std::isnan(dem_flow[i]) ? "failed" : fmt(dem_flow[i], 5)) << " | "
         << (std::isnan(dem_ci[i]) ? "" : "± " + fmt(dem_ci[i], 3)) << " | " << (std::isnan(dem_revolutions[i]) ? "" : fmt(dem_revolutions[i], 3)) << " | "
         << (std::isnan(r) ? "" : fmt(r, 5)) << " | "
         << (std::isnan(e) ? "" : fmt(e, 3)) << " |\n";
      out.sweep_rpm.push_back(dem_speeds[i]);
      out.sweep_dem_kg_s.push_back(dem_flow[i]);
      out.sweep_reduced_kg_s.push_back(r);
    }
    md << "\n";
    io::write_file_atomic(options.out_dir / "speed_sweep.csv", w.str());
    out.files.push_back("speed_sweep.csv");
    summary["sweep"] = sj;
    if (charts) {
      io::XYChart ch{"Mass flow against screw speed (calibrated parameters)", "screw speed (r/min)", "mass flow (kg/s)", {}, {}, false};
      io::Series d{"DEM (95 % CI)", {}, {}, {}, io::SeriesStyle::ErrorBars};
      for (std::size_t i = 0; i < dem_speeds.size(); ++i)
        if (!std::isnan(dem_flow[i])) {
          d.x.push_back(dem_speeds[i]);
          d.y.push_back(dem_flow[i]);
          d.y_error.push_back(std::isnan(dem_ci[i]) ? 0.0 : dem_ci[i]);
        }
      ch.series.push_back(d);
      io::Series rs{"reduced model", {}, {}, {}, io::SeriesStyle::LinesPoints};
      for (std::size_t i = 0; i < red_speeds.size(); ++i)
        if (!std::isnan(red_flow[i])) {
          rs.x.push_back(red_speeds[i]);
          rs.y.push_back(red_flow[i]);
        }
      if (!rs.x.empty()) ch.series.push_back(rs);
      ch.series.push_back({"measured", {target_rpm}, {target}, {}, io::SeriesStyle::Points});
      io::render_png(ch, options.out_dir / "mass_flow_vs_speed.png", 800, 500);
      out.files.push_back("mass_flow_vs_speed.png");
      md << "![Mass flow against speed](mass_flow_vs_speed.png)\n\n";
    }
  }

  // ---- (4b) the reduced model judged against the DEM sweep runs (issue #7: the DEM is the measurement) -----------
  {
    std::vector<SweepObservation> runs;
    for (std::size_t i = 0; i < dem_speeds.size(); ++i)
      if (!std::isnan(dem_flow[i])) runs.push_back({dem_speeds[i], dem_flow[i], dem_ci[i]});
    const bool verification_in_sweep = std::find(dem_speeds.begin(), dem_speeds.end(), target_rpm) != dem_speeds.end();
    if (std::isfinite(out.dem_kg_s) && out.dem_kg_s > 0 && !verification_in_sweep)  // the verification run at its speed
      runs.push_back({target_rpm, out.dem_kg_s, out.ci95_kg_s});
    std::optional<calib::ReducedModelCard> judged;
    if (const auto* reduced_model = dynamic_cast<const ReducedEvaluator*>(reduced_ev.get())) {
      EvaluationInput in;
      in.case_id = card.case_id();
      in.parameters = camp.calibrated;
      in.speed_rpm = target_rpm;
      judged.emplace();
      judged->name = "reduced model at the calibrated point";
      judged->parameters = reduced_model->parameters_for(in);
    }
    io::Json dj;
    const auto verdict = judge_sweep_discrepancy(judged ? &*judged : nullptr, runs, dj);
    md << verdict.markdown;
    summary["discrepancy"] = dj;
    out.notes.insert(out.notes.end(), verdict.notes.begin(), verdict.notes.end());
  }

  // ---- (5) the study's printed tables, re-analysed ----------------------------------------------------------------
  say("re-analysis of the study's printed tables");
  StudyOptions so;
  so.card = options.reference_card.empty() ? builtin_study_card() : options.reference_card;
  so.out_dir = options.out_dir / "reference_study";
  so.charts = charts;
  so.progress = options.progress;
  const auto ref = run_study(so);
  for (const auto& f : ref.files) out.files.push_back("reference_study/" + f);
  md << "## 5. The study's printed tables, re-analysed\n\nRecomputed from the study's own data: "
     << "[reference_study/summary.md](reference_study/summary.md). " << ref.findings.size()
     << " discrepancies between the printed study and the recomputation:\n\n";
  for (const auto& f : ref.findings) md << "- " << f << "\n";
  md << "\n";

  // ---- summary ----------------------------------------------------------------------------------------------------
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!out.notes.empty()) {
    md << "## Notes\n\n";
    for (const auto& n : out.notes) md << "- " << n << "\n";
    md << "\n";
  }
  md << "Wall time " << fmt(out.wall_s, 3) << " s.\n";
  summary["measured_kg_s"] = target;
  summary["measured_rpm"] = target_rpm;
  summary["backend"] = card.backend;
  summary["campaign_card"] = model_relative(card.source);
  summary["dem_case"] = model_relative(case_path);
  summary["quick"] = options.quick;
  summary["bulk_density"] = {{"target_kg_m3", card.bulk_density_kg_m3}, {"particle_density_kg_m3", dens.particle_density_kg_m3},
                             {"standard_error_kg_m3", dens.standard_error_kg_m3}, {"simulated_kg_m3", dens.bulk_density_kg_m3},
                             {"converged", dens.converged}};
  summary["selected"] = camp.selected;
  summary["optimum"] = number_map(out.optimum);
  summary["calibrated"] = number_map(camp.calibrated);
  summary["predicted_kg_s"] = {
      {"value", io::json_number(band.value)},
      {"pi_low", pi_has_width ? io::json_number(band.low) : io::Json(nullptr)},
      {"pi_high", pi_has_width ? io::json_number(band.high) : io::Json(nullptr)},
      {"pi_basis", pi_has_width ? io::Json(band.basis) : io::Json(nullptr)},
      {"calibration_sd_kg_s", band.basis == "surrogate" ? io::json_number(band.calibration_sd_kg_s) : io::Json(nullptr)},
      {"residual_sd_kg_s", band.basis == "surrogate" ? io::json_number(band.residual_sd_kg_s) : io::Json(nullptr)},
      {"verification_inside_pi", pi_has_width ? io::Json(out.dem_kg_s >= band.low && out.dem_kg_s <= band.high) : io::Json(nullptr)}};
  summary["verification"] = {
      {"dem_kg_s", io::json_number(out.dem_kg_s)},
      {"ci95_kg_s", io::json_number(out.ci95_kg_s)},
      {"relative_error", io::json_number(out.relative_error)},
      {"steady", steady},
      {"rpm", target_rpm},
      {"dem_parameters", number_map(dem_point)},
      {"mode", full_mode ? "full" : "periodic"},
      {"case", model_relative(verification_case_path)},
      {"revolutions", io::json_number(verification_revolutions)},
      {"duration_s", io::json_number(vrun.result.simulated_time_s)},
      {"planned_duration_s", io::json_number(vcase.conveyor.duration_s)},
      {"extensions", vrun.result.extensions},
      {"steady_start_s", io::json_number(vrun.result.steady_start_s)},
      {"batches", vrun.result.mass_flow.estimate.batches},
      {"ci95_relative", io::json_number(out.ci95_kg_s / std::abs(out.dem_kg_s))},
      {"within_2_percent", std::abs(out.relative_error) <= 0.02},
      // The campaign's surrogate is fitted on full-conveyor runs; no slice run enters the main job.
      {"slice_proxy", full_mode ? io::Json(nullptr) : io::Json("the verification ran on a periodic slice (a proxy)")}};
  summary["reference_study_findings"] = ref.findings.size();
  summary["notes"] = out.notes;
  summary["wall_s"] = out.wall_s;
  io::write_json(options.out_dir / "summary.json", summary);
  io::write_file_atomic(options.out_dir / "summary.md", md.str());
  out.files.push_back("summary.json");
  out.files.push_back("summary.md");
  say("report written to " + options.out_dir.string() + " (" + std::to_string(out.files.size()) + " files, " + fmt(out.wall_s, 3) + " s)");
  return out;
}

}  // namespace auger::pipeline
