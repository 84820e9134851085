#include <limits>

#include "auger/pipeline/models_dir.hpp"
#include "auger/pipeline/study.hpp"

namespace auger::pipeline {

namespace {
constexpr double inf = std::numeric_limits<double>::infinity();

io::TableSpec factor_spec(const std::string& doc) {
  io::TableSpec f("factor", doc, true);
  f.string("name", std::nullopt, {}, "column name of the factor in the data file")
      .string("description", std::string{}, {}, "what the factor is, in words")
      .real("low", "", std::nullopt, -inf, inf, "actual value at coded −1")
      .real("high", "", std::nullopt, -inf, inf, "actual value at coded +1")
      .string("unit", std::string{}, {}, "unit of the actual values");
  return f;
}

io::TableSpec printed_fit_spec(const std::string& name, const std::string& doc) {
  io::TableSpec t(name, doc);
  for (const char* k : {"r2", "adj_r2", "pred_r2", "cv_percent", "adeq_precision", "model_f", "lack_of_fit_f",
                        "lack_of_fit_p", "model_ss", "residual_ss"})
    t.string(k, std::string{}, {}, std::string("value printed by the source for ") + k + ", as printed (\"\" = not printed)");
  return t;
}

io::TableSpec make_spec() {
  io::TableSpec root("", "A study card: the data and printed results of a DEM calibration study re-analysed by `auger study`. "
                         "Data file names are relative to the card's directory and may not leave it.");
  io::TableSpec study("study", "What the study is and what it calibrates to", false, true);
  study.string("title", std::nullopt, {}, "title of the study")
      .string("source", std::string{}, {}, "citation of the publication the tables come from")
      .real("target_mass_flow_kg_s", "kg/s", std::nullopt, 0.0, 1e4, "measured mass flow the calibration aims at")
      .real("target_speed_rpm", "r/min", 100.0, 0.0, 1e4, "screw speed of the measured mass flow")
      .real("bulk_density_kg_m3", "kg/m^3", 500.13, 1.0, 1e5, "measured bulk density")
      .real("confidence", "", 0.95, 0.5, 0.9999, "level of confidence and prediction intervals");
  root.table(study);

  io::TableSpec scr("screening", "Plackett–Burman (or other two-level) screening stage", false, true);
  scr.string("data", std::nullopt, {}, "CSV with coded −1/0/+1 columns and the response")
      .string("response", "mass_flow_kg_s", {}, "response column")
      .string("dummies", std::string{}, {}, "comma-separated dummy (unassigned) columns used as the error estimate")
      .real("significance_alpha", "", 0.01, 1e-6, 0.5, "a factor is significant when its p-value is below this")
      .table(factor_spec("one assigned factor of the screening design (in column order)"));
  io::TableSpec pscr("printed", "Table 4 as printed, in the order of the factors");
  pscr.string("effect", std::string{}, {}, "printed effects, comma-separated, digits as printed")
      .string("sum_of_squares", std::string{}, {}, "printed sums of squares, comma-separated, digits as printed")
      .string("contribution_percent", std::string{}, {}, "printed contributions (%), comma-separated")
      .string("rank", std::string{}, {}, "printed ranks, comma-separated");
  scr.table(pscr);
  root.table(scr);

  io::TableSpec path("path", "Steepest-ascent stage: the runs along the path", false, true);
  path.string("data", std::nullopt, {}, "CSV with one row per step")
      .string("step_column", "no", {}, "column numbering the steps")
      .string("factors", std::nullopt, {}, "comma-separated factor columns (actual units)")
      .string("screening_factors", std::string{}, {}, "the screening factors these columns stand for, same order")
      .string("response", "mass_flow_kg_s", {}, "response column")
      .string("printed_relative_error", std::string{}, {}, "column of relative errors (%) as printed (optional)");
  root.table(path);

  io::TableSpec rs("response_surface", "Box–Behnken (or other) response-surface stage", false, true);
  rs.string("data", std::nullopt, {}, "CSV with coded factor columns and the response")
      .string("response", "mass_flow_kg_s", {}, "response column")
      .string("model", "quadratic", {}, "model of the full fit: linear, 2fi, quadratic or a term list")
      .real("alpha_out", "", 0.05, 1e-6, 0.5, "alpha-out of the hierarchical backward elimination")
      .string("solution_rule", "nearest-centre", {"nearest-centre", "least-variance"},
              "which point of the surface ŷ = target is reported")
      .table(factor_spec("one factor of the response-surface design; low/high are the actual values at coded ±1"));
  io::TableSpec prs("printed", "Tables 7–8 and §4.1 as printed");
  prs.table(printed_fit_spec("full", "Table 7 (full model)"));
  prs.table(printed_fit_spec("reduced", "Table 8 (reduced model)"));
  prs.reals("optimum", "", std::vector<double>{}, -inf, inf, "printed optimum in actual units, factor order")
      .real("verification_mass_flow_kg_s", "kg/s", 0.0, 0.0, 1e4, "mass flow of the verification run at the printed optimum (0 = none)");
  rs.table(prs);
  root.table(rs);
  return root;
}
}  // namespace

const io::TableSpec& study_card_spec() {
  static const io::TableSpec spec = make_spec();
  return spec;
}

std::filesystem::path builtin_study_card() { return models_dir() / "studies" / "wheat_flour_reference" / "study.toml"; }

}  // namespace auger::pipeline
