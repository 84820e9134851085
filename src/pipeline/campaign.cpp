// The campaign pipeline: screening → steepest path → Box–Behnken → optimum → verification → speed sweep, with
// live evaluations through the Runner. Methods: Montgomery, Design and Analysis of Experiments, 8th ed.
// (§6.5 screening, §11.2 steepest ascent, §11.4 Box–Behnken), as applied by the reference study.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

#include "auger/core/error.hpp"
#include "auger/io/atomic_file.hpp"
#include "auger/io/chart.hpp"
#include "auger/io/csv.hpp"
#include "auger/io/json.hpp"
#include "auger/pipeline/campaign.hpp"
#include "auger/pipeline/stats_report.hpp"
#include "auger/stats/distributions.hpp"
#include "auger/stats/terms.hpp"

namespace auger::pipeline {

namespace fs = std::filesystem;
using io::Json;
using io::json_number;

namespace {

enum StageId : std::uint64_t { screening_stage = 1, path_stage = 2, rs_stage = 3, verification_stage = 4, sweep_stage = 5 };

/// Seed of replicate `rep` of point `point` in a stage: distinct and reproducible.
std::uint64_t run_seed(std::uint64_t base, StageId stage, std::size_t point, int rep) {
  return mix_seed(base ^ mix_seed((static_cast<std::uint64_t>(stage) << 48) ^ (static_cast<std::uint64_t>(point) << 16) ^
                                  static_cast<std::uint64_t>(rep)));
}

struct PointResult {
  bool ok = false;
  double mean = std::nan("");
  double std_error = std::nan("");  ///< of the mean: from replicates (n >= 2) or the backend's own
  std::vector<double> values;
  std::string reason;
};

class Stages {
 public:
  Stages(const CampaignCard& card, Runner& runner, CampaignOutcome& out) : card_(card), runner_(runner), out_(out) {}

  /// Evaluates every point `replicates` times; a point is ok when at least one replicate is.
  std::vector<PointResult> evaluate(const std::string& stage, StageId id, const std::vector<std::map<std::string, double>>& points,
                                    const std::vector<double>& speeds, int replicates, std::size_t first_index = 0) {
    std::vector<EvaluationInput> inputs;
    for (std::size_t i = 0; i < points.size(); ++i)
      for (int r = 0; r < replicates; ++r) {
        EvaluationInput in;
        in.case_id = card_.case_id();
        in.parameters = points[i];
        in.speed_rpm = speeds[i];
        in.seed = run_seed(card_.seed, id, first_index + i, r);
        inputs.push_back(std::move(in));
      }
    const auto records = runner_.run(inputs, stage);
    std::vector<PointResult> res(points.size());
    auto record_point = [&](std::size_t i) {  // campaign.json "points": what `auger campaign compare` re-evaluates
      const auto& pr = res[i];
      Json params;
      for (const auto& [n, v] : points[i]) params[n] = json_number(v);
      Json runs = Json::array(), seeds = Json::array();
      for (double v : pr.values) runs.push_back(json_number(v));
      for (int r = 0; r < replicates; ++r) seeds.push_back(inputs[i * static_cast<std::size_t>(replicates) + static_cast<std::size_t>(r)].seed);
      points_.push_back({{"stage", stage}, {"point", first_index + i + 1}, {"speed_rpm", json_number(speeds[i])}, {"parameters", params}, {"seeds", seeds},
                         {"runs_kg_s", runs}, {"mass_flow_kg_s", pr.ok ? json_number(pr.mean) : Json(nullptr)},
                         {"std_error_kg_s", pr.ok ? json_number(pr.std_error) : Json(nullptr)}, {"ok", pr.ok}, {"reason", pr.reason}});
    };
    for (std::size_t i = 0; i < points.size(); ++i) {
      auto& pr = res[i];
      double se_backend = std::nan("");
      for (int r = 0; r < replicates; ++r) {
        const auto& rec = records[i * static_cast<std::size_t>(replicates) + static_cast<std::size_t>(r)];
        if (rec.result.ok()) {
          pr.values.push_back(rec.result.mass_flow_kg_s);
          se_backend = rec.result.std_error_kg_s;
        } else {
          pr.reason = to_string(rec.result.failure) + ": " + rec.result.reason;
        }
      }
      pr.ok = !pr.values.empty();
      if (!pr.ok) {
        out_.failed.push_back({stage, static_cast<int>(first_index + i + 1), pr.reason});
        record_point(i);
        continue;
      }
      const double n = static_cast<double>(pr.values.size());
      pr.mean = std::accumulate(pr.values.begin(), pr.values.end(), 0.0) / n;
      if (pr.values.size() >= 2) {
        double ss = 0;
        for (double v : pr.values) ss += (v - pr.mean) * (v - pr.mean);
        pr.std_error = std::sqrt(ss / (n - 1) / n);
      } else {
        pr.std_error = se_backend;
      }
      if (pr.values.size() < static_cast<std::size_t>(replicates))
        out_.notes.push_back(stage + " point " + std::to_string(first_index + i + 1) + ": " +
                             std::to_string(replicates - static_cast<int>(pr.values.size())) + " of " + std::to_string(replicates) +
                             " replicates failed (" + pr.reason + "); the mean uses the others");
      record_point(i);
    }
    return res;
  }

  /// Every evaluated point of every stage, in evaluation order.
  const Json& points() const { return points_; }

  const CampaignCard& card_;
  Runner& runner_;
  CampaignOutcome& out_;
  Json points_ = Json::array();
};

std::string join(const std::vector<std::string>& v, const std::string& sep = ", ") {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : sep) + x;
  return s.empty() ? std::string("none") : s;
}

std::string failed_list(const CampaignOutcome& out, const std::string& stage) {
  std::vector<std::string> l;
  for (const auto& f : out.failed)
    if (f.stage == stage) l.push_back("point " + std::to_string(f.point) + " (" + f.reason + ")");
  return join(l, "; ");
}

class Report {
 public:
  Report(fs::path dir, bool charts) : dir_(std::move(dir)), charts_(charts && io::chart_renderer_available()) {}
  void text(const std::string& name, const std::string& content, std::vector<std::string>& files) {
    io::write_file_atomic(dir_ / name, content);
    files.push_back(name);
  }
  template <class Chart>
  bool chart(const std::string& name, const Chart& c, std::vector<std::string>& files, int w = 900, int h = 600) {
    if (!charts_) return false;
    io::render_png(c, dir_ / name, w, h);
    files.push_back(name);
    return true;
  }
  bool charts() const { return charts_; }

 private:
  fs::path dir_;
  bool charts_;
};

}  // namespace

CampaignOutcome run_campaign(const CampaignCard& card, Evaluator& evaluator, const CampaignOptions& options) {
  if (options.out_dir.empty()) throw InputError("campaign", "no report directory given", "pass --out DIR");
  io::ensure_writable_directory(options.out_dir);
  RunnerOptions ro;
  ro.cache_dir = options.cache_dir.empty() ? options.out_dir / "cache" : options.cache_dir;
  ro.jobs = options.jobs;
  ro.progress = options.progress;
  ro.progress_sink = options.progress_sink;
  ro.distribution = options.distribution;
  Runner runner(evaluator, ro);
  CampaignOutcome out;
  Stages st(card, runner, out);
  Report rep(options.out_dir, options.charts);
  auto say = [&](const std::string& s) {
    if (options.progress) options.progress(s);
  };
  const double target = card.target_mass_flow_kg_s;
  std::ostringstream md;
  Json cj;  // campaign.json: results only (deterministic; no timings, no cache statistics)
  md << "# " << card.title << "\n\nCase: material `" << card.material << "`, geometry `" << card.geometry << "`, run mode `"
     << card.run_mode << "`; backend `" << card.backend << "` (" << evaluator.version() << "). Target: " << fmt(target, 4)
     << " kg/s at " << fmt(card.target_speed_rpm, 4) << " r/min, bulk density " << fmt(card.bulk_density_kg_m3, 5)
     << " kg/m³. Replicates per point: " << card.replicates << ", base seed " << card.seed << ".\n\n";
  cj["card"] = card.source.string();
  cj["case"] = {{"material", card.material}, {"geometry", card.geometry}, {"run_mode", card.run_mode}, {"backend", card.backend},
                {"evaluator_version", evaluator.version()}};
  cj["target"] = {{"mass_flow_kg_s", target}, {"speed_rpm", card.target_speed_rpm}, {"bulk_density_kg_m3", card.bulk_density_kg_m3}};

  // ---- (1) bulk density ---------------------------------------------------------------------------------------
  const std::string bulk_note = "Stage 1 (bulk-density calibration) is backend-specific and not available for the '" +
                                card.backend + "' backend: skipped; the measured bulk density " + fmt(card.bulk_density_kg_m3, 5) +
                                " kg/m³ is recorded only.";
  out.notes.push_back(bulk_note);
  md << "## 1. Bulk density\n\n" << bulk_note << "\n\n";
  cj["bulk_density"] = {{"status", "not available"}, {"note", bulk_note}};

  // A stage that cannot go on (too few significant factors, failed runs, ...) stops the campaign: campaign.json and
  // summary.md are still written, complete up to that stage and with a "stopped" entry, and the error is rethrown.
  std::string current_stage = "screening";
  try {
    // ---- (2) screening ------------------------------------------------------------------------------------------
    current_stage = "screening";
    std::vector<stats::Factor> sfac;
    for (const auto& f : card.factors) sfac.push_back({f.name, f.low, f.high, f.unit});
    const auto pb = stats::plackett_burman(sfac, card.screening_runs, card.screening_centre_runs, false, card.dummy_prefix);
    const Eigen::MatrixXd pb_actual = pb.actual();
    std::map<std::string, double> fixed;
    for (const auto& [n, v] : card.fixed) fixed[n] = v;
    std::vector<std::map<std::string, double>> pts;
    for (Eigen::Index r = 0; r < pb.n_runs(); ++r) {
      auto p = fixed;
      for (std::size_t j = 0; j < card.factors.size(); ++j) p[card.factors[j].name] = pb_actual(r, static_cast<Eigen::Index>(j));
      pts.push_back(p);
    }
    say("screening: " + std::to_string(pts.size()) + " Plackett–Burman runs");
    const auto pb_res = st.evaluate("screening", screening_stage, pts, std::vector<double>(pts.size(), card.target_speed_rpm), card.replicates);
    std::vector<Eigen::Index> ok_rows;
    for (Eigen::Index r = 0; r < pb.n_runs(); ++r)
      if (pb_res[static_cast<std::size_t>(r)].ok) ok_rows.push_back(r);
    {
      std::vector<std::string> h{"run"};
      for (Eigen::Index j = 0; j < pb.n_columns(); ++j) h.push_back(pb.factors[static_cast<std::size_t>(j)].name + "_coded");
      for (const auto& f : card.factors) h.push_back(f.name);
      h.insert(h.end(), {"mass_flow_kg_s", "status"});
      io::CsvWriter w(h);
      for (Eigen::Index r = 0; r < pb.n_runs(); ++r) {
        std::vector<std::string> row{std::to_string(r + 1)};
        for (Eigen::Index j = 0; j < pb.n_columns(); ++j) row.push_back(io::format_double(pb.coded(r, j)));
        for (std::size_t j = 0; j < card.factors.size(); ++j) row.push_back(io::format_double(pb_actual(r, static_cast<Eigen::Index>(j))));
        const auto& pr = pb_res[static_cast<std::size_t>(r)];
        row.push_back(pr.ok ? io::format_double(pr.mean) : "");
        row.push_back(pr.ok ? "ok" : "failed: " + pr.reason);
        w.row(row);
      }
      rep.text("screening_design.csv", w.str(), out.files);
    }
    {
      Eigen::MatrixXd coded(static_cast<Eigen::Index>(ok_rows.size()), pb.n_columns());
      Eigen::VectorXd y(static_cast<Eigen::Index>(ok_rows.size()));
      for (std::size_t i = 0; i < ok_rows.size(); ++i) {
        coded.row(static_cast<Eigen::Index>(i)) = pb.coded.row(ok_rows[i]);
        y(static_cast<Eigen::Index>(i)) = pb_res[static_cast<std::size_t>(ok_rows[i])].mean;
      }
      std::vector<std::string> names;
      for (const auto& f : pb.factors) names.push_back(f.name);
      try {
        out.screening = stats::analyse_screening(names, pb.is_dummy, coded, y, {}, "screening runs");
      } catch (const Error& e) {
        throw ModelError("campaign screening: " + std::to_string(ok_rows.size()) + " of " + std::to_string(pb.n_runs()) +
                         " runs succeeded (failed: " + failed_list(out, "screening") + "); too few for the analysis: " + e.what() +
                         ". Fix the failing runs (or widen the design) and run the campaign again: finished runs are cached.");
      }
    }
    if (ok_rows.size() < static_cast<std::size_t>(pb.n_runs()))
      out.notes.push_back("screening: " + std::to_string(pb.n_runs() - static_cast<Eigen::Index>(ok_rows.size())) +
                          " failed run(s) dropped from the analysis (" + failed_list(out, "screening") +
                          "); the design is no longer balanced, effects are differences of the remaining means");
    {
      std::vector<const stats::ScreeningTerm*> sig;
      for (const auto& t : out.screening.terms)
        if (!t.dummy && out.screening.tests_available && t.p_value < card.significance_alpha) sig.push_back(&t);
      std::sort(sig.begin(), sig.end(), [](auto* a, auto* b) { return a->rank < b->rank; });
      for (std::size_t i = 0; i < sig.size() && i < static_cast<std::size_t>(card.max_factors); ++i) out.selected.push_back(sig[i]->name);
      if (sig.size() > out.selected.size())
        out.notes.push_back("screening: " + std::to_string(sig.size()) + " factors reached p < " + fmt(card.significance_alpha, 3) +
                            "; the " + std::to_string(out.selected.size()) + " of highest rank go on (max_factors)");
    }
    Json sj = screening_to_json(out.screening);
    sj["significance_alpha"] = card.significance_alpha;
    sj["max_factors"] = card.max_factors;
    sj["selected"] = out.selected;
    rep.text("screening.json", io::to_json_text(sj), out.files);
    cj["screening"] = sj;
    {
      std::vector<std::size_t> order(out.screening.terms.size());
      std::iota(order.begin(), order.end(), 0);
      std::sort(order.begin(), order.end(), [&](auto a, auto b) {
        return std::abs(out.screening.terms[a].effect) > std::abs(out.screening.terms[b].effect);
      });
      io::BarChart pareto;
      pareto.title = "Pareto chart of effects on mass flow (screening)";
      pareto.value_label = "|effect| (kg/s)";
      pareto.highlight_label = "selected";
      pareto.normal_label = "not selected / dummy";
      for (auto i : order) {
        const auto& t = out.screening.terms[i];
        pareto.categories.push_back(t.dummy ? t.name + " (dummy)" : t.name);
        pareto.values.push_back(std::abs(t.effect));
        pareto.highlight.push_back(std::find(out.selected.begin(), out.selected.end(), t.name) != out.selected.end());
      }
      rep.chart("screening_pareto.png", pareto, out.files, 1000, 600);
    }
    md << "## 2. Screening (Plackett–Burman, " << pb.n_runs() << " runs)\n\n"
       << "Rule: a factor is significant when p < " << fmt(card.significance_alpha, 3) << " against the " << out.screening.error_source
       << "; at most " << card.max_factors << " significant factors, by rank, go on.\n\n"
       << screening_markdown(out.screening) << "\nSelected: " << join(out.selected) << ".\n\n";
    if (rep.charts()) md << "![Pareto chart](screening_pareto.png)\n\n";
    if (out.selected.size() < 2)
      throw ModelError("campaign screening: " + std::to_string(out.selected.size()) + " factor(s) reached p < " +
                       fmt(card.significance_alpha, 3) + " (selected: " + join(out.selected) +
                       "); the response-surface stage needs at least two. Raise [screening] significance_alpha or replicate the runs "
                       "(see screening.json in the report directory).");

    // ---- (3) steepest path --------------------------------------------------------------------------------------
    current_stage = "path";
    std::map<std::string, double> base = fixed;  // non-selected factors at their hold values
    std::vector<const CampaignFactor*> sel;
    for (const auto& f : card.factors) {
      base[f.name] = f.hold ? *f.hold : 0.5 * (f.low + f.high);
    }
    for (const auto& n : out.selected)
      for (const auto& f : card.factors)
        if (f.name == n) sel.push_back(&f);
    std::vector<stats::Factor> path_factors;
    path_factors.reserve(sel.size());
    for (auto* f : sel) path_factors.push_back({f->name, f->low, f->high, f->unit});
    const Eigen::VectorXd coef = stats::screening_coefficients(out.screening, out.selected);
    Eigen::Index base_idx = 0;
    coef.cwiseAbs().maxCoeff(&base_idx);
    auto with = [&](const Eigen::VectorXd& actual) {
      auto p = base;
      for (std::size_t j = 0; j < sel.size(); ++j) p[sel[j]->name] = actual(static_cast<Eigen::Index>(j));
      return p;
    };
    Eigen::VectorXd centre(static_cast<Eigen::Index>(sel.size()));
    for (std::size_t j = 0; j < sel.size(); ++j) centre(static_cast<Eigen::Index>(j)) = 0.5 * (sel[j]->low + sel[j]->high);
    const auto c_res = st.evaluate("path", path_stage, {with(centre)}, {card.target_speed_rpm}, card.replicates, 0);
    if (!c_res[0].ok)
      throw ModelError("campaign path: the run at the design centre failed (" + c_res[0].reason +
                       "); the path direction cannot be chosen. Fix the run and start the campaign again.");
    out.centre_mass_flow_kg_s = c_res[0].mean;
    out.direction = out.centre_mass_flow_kg_s < target ? stats::PathDirection::ascent : stats::PathDirection::descent;
    out.path.push_back({0, centre, c_res[0].mean, true});
    stats::SteepestPathOptions po;
    po.base_factor = out.selected[static_cast<std::size_t>(base_idx)];
    po.base_step_actual = card.base_step_coded * path_factors[static_cast<std::size_t>(base_idx)].half_range();
    po.direction = out.direction;
    po.include_origin = false;
    auto inside = [&](const Eigen::VectorXd& a) {
      for (std::size_t j = 0; j < sel.size(); ++j)
        if (a(static_cast<Eigen::Index>(j)) < sel[j]->allowed_min || a(static_cast<Eigen::Index>(j)) > sel[j]->allowed_max) return false;
      return true;
    };
    bool truncated = false;
    int n_steps = card.path_steps;
    stats::SteepestPath path;
    while (true) {
      po.n_steps = n_steps;
      path = stats::steepest_path(path_factors, coef, po);
      std::vector<std::map<std::string, double>> new_pts;
      std::vector<int> new_steps;
      for (const auto& p : path.points) {
        if (p.step < static_cast<int>(out.path.size())) continue;
        if (!inside(p.actual)) {
          truncated = true;
          break;
        }
        new_pts.push_back(with(p.actual));
        new_steps.push_back(p.step);
      }
      const auto r = st.evaluate("path", path_stage, new_pts, std::vector<double>(new_pts.size(), card.target_speed_rpm),
                                 card.replicates, out.path.size());
      for (std::size_t i = 0; i < r.size(); ++i)
        out.path.push_back({new_steps[i], path.points[static_cast<std::size_t>(new_steps[i] - 1)].actual, r[i].mean, r[i].ok});
      int best = -1;
      for (std::size_t i = 0; i < out.path.size(); ++i)
        if (out.path[i].ok && (best < 0 || std::abs(out.path[i].mass_flow_kg_s - target) <
                                               std::abs(out.path[static_cast<std::size_t>(best)].mass_flow_kg_s - target)))
          best = static_cast<int>(i);
      out.best_step = best;
      if (truncated || best + 1 < static_cast<int>(out.path.size()) || n_steps >= card.path_max_steps) break;
      ++n_steps;  // the best step is the last one: the target is not bracketed yet, extend the path
    }
    if (truncated)
      out.notes.push_back("path: step " + std::to_string(out.path.size()) + " would leave a factor's allowed range; the path ends at step " +
                          std::to_string(out.path.size() - 1));
    // the best step and its neighbours bound the response-surface design
    const auto& bp = out.path[static_cast<std::size_t>(out.best_step)];
    Eigen::VectorXd lower_nb = out.best_step > 0 ? out.path[static_cast<std::size_t>(out.best_step - 1)].actual
                                                 : Eigen::VectorXd(centre - path.step_actual);
    if (out.best_step == 0 && !inside(lower_nb)) {
      lower_nb = bp.actual;
      out.notes.push_back("path: the centre is the best step and the step before it leaves the allowed range; the centre bounds the design");
    }
    Eigen::VectorXd upper_nb = out.best_step + 1 < static_cast<int>(out.path.size())
                                   ? out.path[static_cast<std::size_t>(out.best_step) + 1].actual
                                   : bp.actual;
    if (out.best_step + 1 >= static_cast<int>(out.path.size()))
      out.notes.push_back("path: the best step is the last one evaluated (target not bracketed within max_steps or the allowed range); "
                          "it bounds the design itself");
    for (std::size_t j = 0; j < sel.size(); ++j) {
      const double a = lower_nb(static_cast<Eigen::Index>(j)), b = upper_nb(static_cast<Eigen::Index>(j));
      if (!(std::abs(a - b) > 0))
        throw ModelError("campaign path: factor '" + sel[j]->name + "' has the same level " + format_value(a) +
                         " at both neighbours of the best step; the response-surface range is empty. Increase [path] base_step_coded.");
      out.rs_factors.push_back({sel[j]->name, std::min(a, b), std::max(a, b), sel[j]->unit});
    }
    {
      std::vector<std::string> h{"step"};
      for (auto* f : sel) h.push_back(f->name);
      h.insert(h.end(), {"mass_flow_kg_s", "relative_error_percent", "status"});
      io::CsvWriter w(h);
      for (const auto& p : out.path) {
        std::vector<std::string> row{std::to_string(p.step)};
        for (Eigen::Index j = 0; j < p.actual.size(); ++j) row.push_back(io::format_double(p.actual(j)));
        row.push_back(p.ok ? io::format_double(p.mass_flow_kg_s) : "");
        row.push_back(p.ok ? io::format_double(100 * std::abs(p.mass_flow_kg_s - target) / target) : "");
        row.push_back(p.ok ? "ok" : "failed");
        w.row(row);
      }
      rep.text("steepest_path.csv", w.str(), out.files);
      io::XYChart ch{"Steepest path: mass flow along the path", "step", "mass flow (kg/s)", {}, {}, false};
      io::Series s{"simulated", {}, {}, {}, io::SeriesStyle::LinesPoints};
      for (const auto& p : out.path)
        if (p.ok) {
          s.x.push_back(p.step);
          s.y.push_back(p.mass_flow_kg_s);
        }
      ch.series.push_back(s);
      ch.lines.push_back({target, "measured target", true});
      rep.chart("steepest_path.png", ch, out.files, 800, 500);
    }
    const char* dir_word = out.direction == stats::PathDirection::ascent ? "ascent" : "descent";
    md << "## 3. Steepest " << dir_word << "\n\nCentre response " << fmt(out.centre_mass_flow_kg_s, 5) << " kg/s is "
       << (out.direction == stats::PathDirection::ascent ? "below" : "above") << " the target " << fmt(target, 4) << " kg/s: "
       << dir_word << ". Base factor " << po.base_factor << " (largest |coefficient|), step " << fmt(card.base_step_coded, 3)
       << " coded units; the other factors move in proportion to their screening coefficients. Non-selected factors are held at "
          "their hold values (default: screening centre).\n\n| step |";
    for (auto* f : sel) md << " " << f->name << " |";
    md << " mass flow (kg/s) | relative error % |\n|---|";
    for (std::size_t j = 0; j < sel.size(); ++j) md << "---:|";
    md << "---:|---:|\n";
    for (const auto& p : out.path) {
      md << "| " << p.step << (p.step == out.best_step ? " (best)" : "") << " |";
      for (Eigen::Index j = 0; j < p.actual.size(); ++j) md << " " << fmt(p.actual(j), 5) << " |";
      md << " " << (p.ok ? fmt(p.mass_flow_kg_s, 5) : "failed") << " | "
         << (p.ok ? fmt(100 * std::abs(p.mass_flow_kg_s - target) / target, 3) : "") << " |\n";
    }
    md << "\nResponse-surface ranges (neighbours of the best step): ";
    for (const auto& f : out.rs_factors) md << f.name << " [" << fmt(f.low, 5) << ", " << fmt(f.high, 5) << "]  ";
    md << "\n\n";
    if (rep.charts()) md << "![Steepest path](steepest_path.png)\n\n";
    {
      Json pj = Json::array();
      for (const auto& p : out.path) {
        Json a = Json::array();
        for (Eigen::Index j = 0; j < p.actual.size(); ++j) a.push_back(json_number(p.actual(j)));
        pj.push_back({{"step", p.step}, {"actual", a}, {"mass_flow_kg_s", p.ok ? json_number(p.mass_flow_kg_s) : Json(nullptr)}});
      }
      cj["path"] = {{"direction", dir_word}, {"centre_mass_flow_kg_s", json_number(out.centre_mass_flow_kg_s)},
                    {"base_factor", po.base_factor}, {"factors", out.selected}, {"points", pj}, {"best_step", out.best_step}};
    }

    // ---- (4) response surface -----------------------------------------------------------------------------------
    current_stage = "response_surface";
    stats::Design rs = out.rs_factors.size() >= 3 ? stats::box_behnken(out.rs_factors, card.bbd_centre_runs)
                                                  : stats::central_composite(out.rs_factors, stats::CcdAlpha::face_centred, card.bbd_centre_runs);
    if (out.rs_factors.size() < 3)
      out.notes.push_back("response surface: Box–Behnken needs three or more factors; a face-centred central composite design is used for two");
    const Eigen::MatrixXd rs_actual = rs.actual();
    pts.clear();
    for (Eigen::Index r = 0; r < rs.n_runs(); ++r) pts.push_back(with(rs_actual.row(r).transpose()));
    say("response surface: " + std::to_string(pts.size()) + " runs");
    const auto rs_res = st.evaluate("response_surface", rs_stage, pts, std::vector<double>(pts.size(), card.target_speed_rpm), card.replicates);
    std::vector<Eigen::Index> rs_ok;
    for (Eigen::Index r = 0; r < rs.n_runs(); ++r)
      if (rs_res[static_cast<std::size_t>(r)].ok) rs_ok.push_back(r);
    stats::RegressionData data;
    for (const auto& f : out.rs_factors) {
      data.factor_names.push_back(f.name);
      data.coding.push_back({f.low, f.high});
    }
    data.response_name = "mass_flow_kg_s";
    data.actual.resize(static_cast<Eigen::Index>(rs_ok.size()), rs.n_columns());
    data.response.resize(static_cast<Eigen::Index>(rs_ok.size()));
    for (std::size_t i = 0; i < rs_ok.size(); ++i) {
      data.actual.row(static_cast<Eigen::Index>(i)) = rs_actual.row(rs_ok[i]);
      data.response(static_cast<Eigen::Index>(i)) = rs_res[static_cast<std::size_t>(rs_ok[i])].mean;
    }
    if (rs_ok.size() < static_cast<std::size_t>(rs.n_runs()))
      out.notes.push_back("response surface: " + std::to_string(rs.n_runs() - static_cast<Eigen::Index>(rs_ok.size())) +
                          " failed run(s) dropped from the fit (" + failed_list(out, "response_surface") + ")");
    try {
      const auto terms = stats::parse_model(card.model, data.factor_names);
      out.full_fit = stats::fit_regression(data, terms);
      out.full_anova = stats::anova(out.full_fit);
      auto be = stats::backward_eliminate(data, terms, card.alpha_out);
      out.reduced_fit = std::move(be.fit);
      out.reduced_anova = std::move(be.anova);
      out.eliminated = std::move(be.steps);
    } catch (const Error& e) {
      throw ModelError("campaign response surface: " + std::to_string(rs_ok.size()) + " of " + std::to_string(rs.n_runs()) +
                       " runs succeeded (failed: " + failed_list(out, "response_surface") + "); the model cannot be fitted: " + e.what());
    }
    stats::OptimizeOptions oo;
    oo.rule = card.solution_rule == "least-variance" ? stats::SolutionRule::least_prediction_variance : stats::SolutionRule::nearest_centre;
    oo.confidence = card.confidence;
    try {
      out.optimum = stats::optimize_to_target(out.reduced_fit, target, oo);
    } catch (const InputError& e) {
      // The target lies outside what the fitted surface reaches in the design region: report the closest
      // achievable point (the extreme of ŷ on the target's side) and carry on with it, saying so.
      const auto range = stats::reachable_range(out.reduced_fit);
      const bool above = target > range.max;
      out.optimum = stats::optimize_extreme(out.reduced_fit, above ? stats::Goal::maximise : stats::Goal::minimise, oo);
      out.target_reached = false;
      std::ostringstream n;
      n << "optimisation: the target " << fmt(target, 4) << " kg/s is outside the reachable range [" << fmt(range.min, 5) << ", "
        << fmt(range.max, 5) << "] kg/s of the fitted surface over the design region (" << e.what()
        << "); the closest achievable point (the " << (above ? "maximum" : "minimum") << " of the surface, " << fmt(out.optimum.prediction.value, 5)
        << " kg/s) is reported and verified instead. Widen the allowed ranges or the path (steepest_path.csv) to reach the target.";
      out.notes.push_back(n.str());
      say("NOTE: " + n.str());
    }
    {
      std::vector<std::string> h{"run"};
      for (const auto& f : out.rs_factors) h.push_back(f.name);
      h.insert(h.end(), {"mass_flow_kg_s", "status"});
      io::CsvWriter w(h);
      for (Eigen::Index r = 0; r < rs.n_runs(); ++r) {
        std::vector<std::string> row{std::to_string(r + 1)};
        for (Eigen::Index j = 0; j < rs.n_columns(); ++j) row.push_back(io::format_double(rs_actual(r, j)));
        const auto& pr = rs_res[static_cast<std::size_t>(r)];
        row.push_back(pr.ok ? io::format_double(pr.mean) : "");
        row.push_back(pr.ok ? "ok" : "failed: " + pr.reason);
        w.row(row);
      }
      rep.text("response_surface_design.csv", w.str(), out.files);
      Json fj = fit_to_json(out.full_fit, out.full_anova);
      rep.text("fit_full.json", io::to_json_text(fj), out.files);
      Json rj = fit_to_json(out.reduced_fit, out.reduced_anova);
      Json steps = Json::array();
      for (const auto& s : out.eliminated) steps.push_back({{"removed", s.removed_term}, {"p", json_number(s.p_value)}});
      rj["backward_elimination"] = steps;
      rep.text("fit_reduced.json", io::to_json_text(rj), out.files);
      Json oj = optimum_to_json(out.optimum, data.factor_names);
      oj["target_reached"] = out.target_reached;
      rep.text("optimum.json", io::to_json_text(oj), out.files);
      cj["response_surface"] = {{"design", out.rs_factors.size() >= 3 ? "box_behnken" : "central_composite_face_centred"},
                                {"full", fj}, {"reduced", rj}, {"optimum", oj}};
      io::XYChart pa{"Predicted vs actual (reduced model)", "actual mass flow (kg/s)", "predicted mass flow (kg/s)", {}, {}, true};
      io::Series s{"runs", {}, {}, {}, io::SeriesStyle::Points};
      for (Eigen::Index i = 0; i < out.reduced_fit.response.size(); ++i) {
        s.x.push_back(out.reduced_fit.response(i));
        s.y.push_back(out.reduced_fit.fitted(i));
      }
      pa.series.push_back(s);
      rep.chart("response_surface_predicted_vs_actual.png", pa, out.files, 700, 700);
      // ŷ over the two first-ranked factors, the others at the optimum; the target contour and the optimum marked
      io::SurfaceChart sc;
      sc.title = "Reduced model: predicted mass flow (kg/s), other factors at the optimum";
      sc.x_label = out.rs_factors[0].name;
      sc.y_label = out.rs_factors[1].name;
      sc.z_label = "mass flow (kg/s)";
      const int n_grid = 41;
      for (int i = 0; i < n_grid; ++i) {
        const double c = -1.0 + 2.0 * i / (n_grid - 1);
        sc.x.push_back(out.rs_factors[0].to_actual(c));
        sc.y.push_back(out.rs_factors[1].to_actual(c));
      }
      Eigen::VectorXd xc = out.optimum.coded;
      for (int j = 0; j < n_grid; ++j)
        for (int i = 0; i < n_grid; ++i) {
          xc(0) = -1.0 + 2.0 * i / (n_grid - 1);
          xc(1) = -1.0 + 2.0 * j / (n_grid - 1);
          sc.z.push_back(out.reduced_fit.predict_coded(xc));
        }
      sc.contour_levels = {target};
      sc.markers = {"optimum", {out.optimum.actual(0)}, {out.optimum.actual(1)}, {}, io::SeriesStyle::Points};
      rep.chart("response_surface_contour.png", sc, out.files, 900, 700);
    }
    md << "## 4. Response surface (" << (out.rs_factors.size() >= 3 ? "Box–Behnken" : "face-centred central composite") << ", "
       << rs.n_runs() << " runs)\n\n### Full model\n\n" << coefficients_markdown(out.full_fit) << "\n" << anova_markdown(out.full_anova)
       << "\n" << fit_statistics_markdown(out.full_anova.fit) << "\n### Reduced model (backward elimination, alpha-out "
       << fmt(card.alpha_out, 3) << ")\n\nRemoved:";
    for (const auto& s : out.eliminated) md << " " << s.removed_term << " (p " << fmt_p(s.p_value) << ")";
    if (out.eliminated.empty()) md << " nothing";
    md << "\n\n" << coefficients_markdown(out.reduced_fit) << "\n" << anova_markdown(out.reduced_anova) << "\n"
       << fit_statistics_markdown(out.reduced_anova.fit) << "\nCoded: " << out.reduced_fit.equation(false) << "\n\nActual: "
       << out.reduced_fit.equation(true) << "\n\n### Optimum\n\n" << optimum_markdown(out.optimum, data.factor_names) << "\n";
    if (rep.charts())
      md << "![Predicted vs actual](response_surface_predicted_vs_actual.png)\n\n![Response surface](response_surface_contour.png)\n\n";

    // ---- (5) verification ---------------------------------------------------------------------------------------
    current_stage = "verification";
    const auto calibrated = with(out.optimum.actual);
    out.calibrated = calibrated;
    {
      const auto v = st.evaluate("verification", verification_stage, {calibrated}, {card.target_speed_rpm}, card.verification_replicates);
      if (!v[0].ok) throw ModelError("campaign verification: every run at the optimum failed (" + v[0].reason + ")");
      out.verification_runs_kg_s = v[0].values;
      out.verification_mean_kg_s = v[0].mean;
      out.verification_error_percent = 100 * (v[0].mean - target) / target;
      const double n = static_cast<double>(v[0].values.size());
      const double q = v[0].values.size() >= 2 ? stats::t_quantile(0.5 + 0.5 * card.confidence, n - 1)
                                               : stats::normal_quantile(0.5 + 0.5 * card.confidence);
      out.verification_ci_low = v[0].mean - q * v[0].std_error;  // NaN when no uncertainty is known
      out.verification_ci_high = v[0].mean + q * v[0].std_error;
      out.verification_within_pi = v[0].mean >= out.optimum.prediction.pi_low && v[0].mean <= out.optimum.prediction.pi_high;
      Json vr = Json::array();
      for (double x : v[0].values) vr.push_back(json_number(x));
      Json vj = {{"runs_kg_s", vr},
                 {"mean_kg_s", json_number(out.verification_mean_kg_s)},
                 {"error_percent", json_number(out.verification_error_percent)},
                 {"confidence", card.confidence},
                 {"ci_low_kg_s", json_number(out.verification_ci_low)},
                 {"ci_high_kg_s", json_number(out.verification_ci_high)},
                 {"predicted_kg_s", json_number(out.optimum.prediction.value)},
                 {"pi_low_kg_s", json_number(out.optimum.prediction.pi_low)},
                 {"pi_high_kg_s", json_number(out.optimum.prediction.pi_high)},
                 {"within_prediction_interval", out.verification_within_pi}};
      rep.text("verification.json", io::to_json_text(vj), out.files);
      cj["verification"] = vj;
      md << "## 5. Verification\n\n" << v[0].values.size() << " run(s) at the optimum: mean " << fmt(out.verification_mean_kg_s, 5)
         << " kg/s, error against the measured " << fmt(target, 4) << " kg/s: " << fmt(out.verification_error_percent, 3) << " % ("
         << fmt(100 * card.confidence, 3) << " % CI of the mean [" << fmt(out.verification_ci_low, 5) << ", " << fmt(out.verification_ci_high, 5)
         << "] kg/s). Predicted " << fmt(out.optimum.prediction.value, 5) << " kg/s, PI [" << fmt(out.optimum.prediction.pi_low, 5) << ", "
         << fmt(out.optimum.prediction.pi_high, 5) << "]: the verification mean is " << (out.verification_within_pi ? "inside" : "**outside")
         << " the prediction interval" << (out.verification_within_pi ? "" : "**") << ".\n\n";
    }

    // ---- (6) speed sweep ----------------------------------------------------------------------------------------
    current_stage = "speed_sweep";
    {
      out.sweep_speeds_rpm = card.sweep_speeds_rpm;
      std::vector<std::map<std::string, double>> sp(card.sweep_speeds_rpm.size(), calibrated);
      const auto s = st.evaluate("speed_sweep", sweep_stage, sp, card.sweep_speeds_rpm, card.replicates);
      std::vector<double> mspeed, mflow;
      if (!card.measured_sweep_csv.empty()) {
        const auto t = io::read_csv(card.measured_sweep_csv);
        mspeed = t.numeric_column("speed_rpm");
        mflow = t.numeric_column("mass_flow_kg_s");
      }
      io::CsvWriter w({"speed_rpm", "mass_flow_kg_s", "measured_kg_s", "error_percent", "status"});
      Json sj2 = Json::array();
      io::Series sim{"simulated (calibrated)", {}, {}, {}, io::SeriesStyle::LinesPoints};
      io::Series meas{"measured", mspeed, mflow, {}, io::SeriesStyle::Points};
      md << "## 6. Speed sweep\n\n| speed (r/min) | mass flow (kg/s) | measured (kg/s) | error % |\n|---:|---:|---:|---:|\n";
      for (std::size_t i = 0; i < s.size(); ++i) {
        const double v = card.sweep_speeds_rpm[i];
        double m = std::nan("");
        for (std::size_t k = 0; k < mspeed.size(); ++k)
          if (std::abs(mspeed[k] - v) <= 1e-9 * std::max(1.0, std::abs(v))) m = mflow[k];
        const double e = s[i].ok ? 100 * (s[i].mean - m) / m : std::nan("");
        out.sweep_mass_flow_kg_s.push_back(s[i].mean);
        out.sweep_measured_kg_s.push_back(m);
        out.sweep_error_percent.push_back(e);
        w.row(std::vector<std::string>{io::format_double(v), s[i].ok ? io::format_double(s[i].mean) : "",
                                       std::isnan(m) ? "" : io::format_double(m), std::isnan(e) ? "" : io::format_double(e),
                                       s[i].ok ? "ok" : "failed: " + s[i].reason});
        sj2.push_back({{"speed_rpm", v}, {"mass_flow_kg_s", json_number(s[i].mean)}, {"measured_kg_s", json_number(m)},
                       {"error_percent", json_number(e)}});
        if (s[i].ok) {
          sim.x.push_back(v);
          sim.y.push_back(s[i].mean);
        }
        md << "| " << fmt(v, 4) << " | " << (s[i].ok ? fmt(s[i].mean, 5) : "failed") << " | " << (std::isnan(m) ? "" : fmt(m, 5))
           << " | " << (std::isnan(e) ? "" : fmt(e, 3)) << " |\n";
      }
      md << "\n";
      if (mspeed.empty()) md << "No measured sweep given ([speed_sweep] measured_csv).\n\n";
      rep.text("speed_sweep.csv", w.str(), out.files);
      cj["speed_sweep"] = sj2;
      io::XYChart ch{"Mass flow against screw speed (calibrated parameters)", "screw speed (r/min)", "mass flow (kg/s)", {}, {}, false};
      ch.series.push_back(sim);
      if (!mspeed.empty()) ch.series.push_back(meas);
      rep.chart("speed_sweep.png", ch, out.files, 800, 500);
      if (rep.charts()) md << "![Speed sweep](speed_sweep.png)\n\n";
    }

  } catch (const Error& e) {
    cj["stopped"] = {{"stage", current_stage}, {"reason", e.what()}};
    cj["notes"] = out.notes;
    cj["points"] = st.points();
    md << "## Campaign stopped at the " << current_stage << " stage\n\n" << e.what() << "\n\nThe tables above and `campaign.json` "
       << "(its `points`: every run so far) hold what was reached; finished runs are cached, so a rerun after the fix repeats none.\n";
    io::write_json(options.out_dir / "campaign.json", cj);
    io::write_file_atomic(options.out_dir / "summary.md", md.str());
    throw;
  }

  // ---- bookkeeping --------------------------------------------------------------------------------------------
  out.runner = runner.statistics();
  {
    io::CsvWriter w({"stage", "point", "reason"});
    Json fj = Json::array();
    for (const auto& f : out.failed) {
      w.row(std::vector<std::string>{f.stage, std::to_string(f.point), f.reason});
      fj.push_back({{"stage", f.stage}, {"point", f.point}, {"reason", f.reason}});
    }
    rep.text("failed_points.csv", w.str(), out.files);
    cj["failed_points"] = fj;
    cj["notes"] = out.notes;
    const auto& r = out.runner;
    Json rj = {{"runs", r.runs}, {"evaluations", r.evaluations}, {"cache_hits", r.cache_hits}, {"retries", r.retries},
               {"failed", r.failed}, {"corrupt_cache_entries", r.corrupt_entries}, {"cache_dir", ro.cache_dir.string()}};
    rep.text("runs.json", io::to_json_text(rj), out.files);
    md << "## Runs\n\n" << r.runs << " runs: " << r.evaluations << " evaluations, " << r.cache_hits << " from the cache, "
       << r.retries << " retries, " << r.failed << " failed, " << r.corrupt_entries << " corrupt cache entries recomputed (runs.json).\n\n";
    if (!out.failed.empty()) {
      md << "Failed points (dropped from their stage's analysis):\n\n";
      for (const auto& f : out.failed) md << "- " << f.stage << " point " << f.point << ": " << f.reason << "\n";
      md << "\n";
    }
    if (!out.notes.empty()) {
      md << "## Notes\n\n";
      for (const auto& n : out.notes) md << "- " << n << "\n";
      md << "\n";
    }
    if (!rep.charts()) md << "Charts were not drawn (disabled, or gnuplot not found).\n";
  }
  {
    Json cal;
    for (const auto& [n, v] : out.calibrated) cal[n] = json_number(v);
    cj["calibrated"] = cal;
  }
  cj["points"] = st.points();
  out.files.push_back("campaign.json");
  out.files.push_back("summary.md");
  io::write_json(options.out_dir / "campaign.json", cj);
  io::write_file_atomic(options.out_dir / "summary.md", md.str());
  return out;
}

CampaignOutcome run_campaign(const CampaignCard& card, const CampaignOptions& options) {
  auto ev = make_evaluator(card);
  return run_campaign(card, *ev, options);
}

}  // namespace auger::pipeline
