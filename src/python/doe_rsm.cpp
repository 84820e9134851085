// auger._auger: designs of experiments, screening of two-level designs, steepest-ascent paths, response-surface
// fits with ANOVA and backward elimination, and optimisation inside the design region.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <tuple>

#include "auger/core/error.hpp"
#include "auger/pipeline/stats_report.hpp"
#include "auger/stats/anova.hpp"
#include "auger/stats/design.hpp"
#include "auger/stats/optimize.hpp"
#include "auger/stats/screening.hpp"
#include "auger/stats/steepest_path.hpp"
#include "auger/stats/terms.hpp"
#include "bindings.hpp"

namespace auger::python {

namespace {

/// (name, low, high, unit) as the Python side passes a factor.
using FactorTuple = std::tuple<std::string, double, double, std::string>;

std::vector<stats::Factor> to_factors(const std::vector<FactorTuple>& factors) {
  std::vector<stats::Factor> out;
  out.reserve(factors.size());
  for (const auto& [name, low, high, unit] : factors) out.push_back({name, low, high, unit});
  return out;
}

const char* kind_name(stats::DesignKind kind) {
  switch (kind) {
    case stats::DesignKind::plackett_burman:
      return "plackett_burman";
    case stats::DesignKind::full_factorial:
      return "full_factorial";
    case stats::DesignKind::fractional_factorial:
      return "fractional_factorial";
    case stats::DesignKind::box_behnken:
      return "box_behnken";
    case stats::DesignKind::central_composite:
      return "central_composite";
    case stats::DesignKind::custom:
      break;
  }
  return "custom";
}

stats::ScreeningOptions screening_options(const std::string& error, bool has_dummies, int n_pooled,
                                          double pooling_alpha) {
  stats::ScreeningOptions o;
  if (error == "dummies")
    o.error = has_dummies ? stats::ScreeningErrorEstimate::dummy_columns : stats::ScreeningErrorEstimate::none;
  else if (error == "pool-smallest")
    o.error = stats::ScreeningErrorEstimate::pool_smallest;
  else if (error == "pool-nonsignificant")
    o.error = stats::ScreeningErrorEstimate::pool_nonsignificant;
  else if (error == "none")
    o.error = stats::ScreeningErrorEstimate::none;
  else
    throw InputError("error='" + error + "'", "unknown error estimate",
                     "use dummies, pool-smallest, pool-nonsignificant or none");
  o.n_pooled = n_pooled;
  o.pooling_alpha = pooling_alpha;
  return o;
}

stats::ScreeningResult screen(const std::vector<std::string>& names, const std::vector<bool>& is_dummy,
                              const Eigen::MatrixXd& coded, const Eigen::VectorXd& response, const std::string& error,
                              int n_pooled, double pooling_alpha, const std::string& where) {
  bool has_dummies = false;
  for (bool d : is_dummy) has_dummies = has_dummies || d;
  return stats::analyse_screening(names, is_dummy, coded, response,
                                  screening_options(error, has_dummies, n_pooled, pooling_alpha), where);
}

/// A response-surface fit with its ANOVA and the backward-elimination steps that led to it.
struct Fit {
  stats::RegressionFit fit;
  stats::AnovaResult anova;
  std::vector<stats::EliminationStep> steps;
};

Fit rsm_fit(const std::vector<std::string>& factor_names, const Eigen::MatrixXd& actual,
            const Eigen::VectorXd& response, const std::string& response_name, const std::string& model,
            double backward, const std::vector<std::tuple<std::string, double, double>>& coding, bool sequential) {
  stats::validate_factor_names(factor_names);
  stats::RegressionData d;
  d.factor_names = factor_names;
  d.actual = actual;
  d.response = response;
  d.response_name = response_name;
  if (!coding.empty()) {  // the named factors as given, the others at the data's min/max (as `rsm fit --coding`)
    d.coding.resize(factor_names.size());
    for (std::size_t i = 0; i < factor_names.size() && static_cast<Eigen::Index>(i) < actual.cols(); ++i) {
      d.coding[i].low = actual.col(static_cast<Eigen::Index>(i)).minCoeff();
      d.coding[i].high = actual.col(static_cast<Eigen::Index>(i)).maxCoeff();
    }
    for (const auto& [name, low, high] : coding) {
      std::size_t idx = factor_names.size();
      for (std::size_t i = 0; i < factor_names.size(); ++i)
        if (factor_names[i] == name) idx = i;
      if (idx == factor_names.size())
        throw InputError("coding " + name, "'" + name + "' is not one of the factors", "name a factor of the fit");
      d.coding[idx].low = low;
      d.coding[idx].high = high;
    }
  }
  const auto terms = stats::parse_model(model, factor_names);
  Fit out;
  if (backward > 0) {
    auto be = stats::backward_eliminate(d, terms, backward);
    out.fit = std::move(be.fit);
    out.steps = std::move(be.steps);
  } else {
    out.fit = stats::fit_regression(d, terms);
  }
  out.anova =
      stats::anova(out.fit, sequential ? stats::SumOfSquaresType::sequential : stats::SumOfSquaresType::partial);
  return out;
}

py::object fit_dict(const Fit& f) {
  io::Json j = pipeline::fit_to_json(f.fit, f.anova);
  io::Json steps = io::Json::array();
  for (const auto& s : f.steps) steps.push_back({{"removed", s.removed_term}, {"p", s.p_value}});
  j["backward_elimination"] = steps;
  return to_python(j);
}

stats::OptimizeOptions optimize_options(const std::string& rule, const std::string& region, double confidence) {
  stats::OptimizeOptions o;
  if (rule != "nearest-centre" && rule != "least-variance")
    throw InputError("rule='" + rule + "'", "unknown solution rule", "use nearest-centre or least-variance");
  if (region != "box" && region != "sphere")
    throw InputError("region='" + region + "'", "unknown design region", "use box or sphere");
  o.rule =
      rule == "least-variance" ? stats::SolutionRule::least_prediction_variance : stats::SolutionRule::nearest_centre;
  o.region.shape = region == "sphere" ? stats::DesignRegion::Shape::sphere : stats::DesignRegion::Shape::box;
  o.confidence = confidence;
  return o;
}

py::object optimize(const Fit& f, const std::string& goal, const py::object& target, const std::string& rule,
                    const std::string& region, double confidence) {
  const auto options = optimize_options(rule, region, confidence);
  stats::OptimumResult best;
  if (goal == "target") {
    if (target.is_none()) throw InputError("optimize", "no target given", "pass target=VALUE, or goal='min' / 'max'");
    best = stats::optimize_to_target(f.fit, target.cast<double>(), options);
  } else if (goal == "min" || goal == "max") {
    best = stats::optimize_extreme(f.fit, goal == "min" ? stats::Goal::minimise : stats::Goal::maximise, options);
  } else {
    throw InputError("goal='" + goal + "'", "unknown goal", "use target, min or max");
  }
  io::Json j = pipeline::optimum_to_json(best, f.fit.factor_names);
  j["model_terms"] = f.fit.term_names;
  return to_python(j);
}

void bind_design(py::module_& m) {
  py::class_<stats::Design>(m, "Design",
                            "An experimental design: one row per run (in run order), one column per factor.")
      .def_property_readonly("kind", [](const stats::Design& d) { return kind_name(d.kind); })
      .def_property_readonly("names",
                             [](const stats::Design& d) {
                               std::vector<std::string> n;
                               for (const auto& f : d.factors) n.push_back(f.name);
                               return n;
                             })
      .def_property_readonly(
          "factors",
          [](const stats::Design& d) {
            std::vector<FactorTuple> f;
            for (const auto& x : d.factors) f.emplace_back(x.name, x.low, x.high, x.unit);
            return f;
          },
          "(name, low, high, unit) per column")
      .def_readonly("is_dummy", &stats::Design::is_dummy)
      .def_readonly("coded", &stats::Design::coded, "runs x columns, coded units (-1, 0, +1, +-alpha)")
      .def_property_readonly("actual", &stats::Design::actual, "runs x columns, actual units (dummy columns coded)")
      .def_readonly("standard_order", &stats::Design::standard_order)
      .def_readonly("run_order", &stats::Design::run_order)
      .def_readonly("defining_relation", &stats::Design::defining_relation)
      .def_readonly("resolution", &stats::Design::resolution)
      .def_readonly("axial_distance", &stats::Design::axial_distance)
      .def_property_readonly("n_runs", &stats::Design::n_runs);
  m.def(
      "plackett_burman",
      [](const std::vector<FactorTuple>& f, int runs, int centre, bool fold, const std::string& prefix) {
        return stats::plackett_burman(to_factors(f), runs, centre, fold, prefix);
      },
      py::arg("factors"), py::arg("runs"), py::arg("centre"), py::arg("foldover"), py::arg("dummy_prefix"));
  m.def(
      "full_factorial",
      [](const std::vector<FactorTuple>& f, int centre) { return stats::full_factorial(to_factors(f), centre); },
      py::arg("factors"), py::arg("centre"));
  m.def(
      "fractional_factorial",
      [](const std::vector<FactorTuple>& f, int p, const std::vector<std::string>& generators, int centre) {
        return stats::fractional_factorial(to_factors(f), p, generators, centre);
      },
      py::arg("factors"), py::arg("p"), py::arg("generators"), py::arg("centre"));
  m.def(
      "box_behnken",
      [](const std::vector<FactorTuple>& f, int centre) { return stats::box_behnken(to_factors(f), centre); },
      py::arg("factors"), py::arg("centre"));
  m.def(
      "central_composite",
      [](const std::vector<FactorTuple>& f, bool rotatable, int centre) {
        return stats::central_composite(to_factors(f),
                                        rotatable ? stats::CcdAlpha::rotatable : stats::CcdAlpha::face_centred, centre);
      },
      py::arg("factors"), py::arg("rotatable"), py::arg("centre"));
  m.def("foldover", &stats::foldover, py::arg("design"));
  m.def("randomise_run_order", &stats::randomise_run_order, py::arg("design"), py::arg("seed"));
  m.def("standard_generators", &stats::standard_generators, py::arg("k"), py::arg("p"));
}

void bind_screening(py::module_& m) {
  m.def(
      "screen",
      [](const std::vector<std::string>& names, const std::vector<bool>& is_dummy, const Eigen::MatrixXd& coded,
         const Eigen::VectorXd& response, const std::string& error, int n_pooled, double pooling_alpha,
         const std::string& where) {
        return to_python(pipeline::screening_to_json(
            screen(names, is_dummy, coded, response, error, n_pooled, pooling_alpha, where)));
      },
      py::arg("names"), py::arg("is_dummy"), py::arg("coded"), py::arg("response"), py::arg("error"),
      py::arg("n_pooled"), py::arg("pooling_alpha"), py::arg("where"));
  m.def(
      "steepest_path",
      [](const std::vector<std::string>& names, const std::vector<bool>& is_dummy, const Eigen::MatrixXd& coded,
         const Eigen::VectorXd& response, const std::string& error, int n_pooled, double pooling_alpha,
         const std::string& where, const std::vector<FactorTuple>& levels, const std::string& base, double step,
         int n_steps, const std::string& direction) {
        const auto s = screen(names, is_dummy, coded, response, error, n_pooled, pooling_alpha, where);
        const auto factors = to_factors(levels);
        std::vector<std::string> path_names;
        path_names.reserve(factors.size());
        for (const auto& f : factors) path_names.push_back(f.name);
        if (direction != "ascent" && direction != "descent")
          throw InputError("direction='" + direction + "'", "unknown direction", "use ascent or descent");
        stats::SteepestPathOptions o;
        o.base_factor = base.empty() && !path_names.empty() ? path_names.front() : base;
        o.base_step_actual = step;
        o.n_steps = n_steps;
        o.direction = direction == "descent" ? stats::PathDirection::descent : stats::PathDirection::ascent;
        const auto path = stats::steepest_path(factors, stats::screening_coefficients(s, path_names), o);
        py::list points;
        for (const auto& p : path.points)
          points.append(py::make_tuple(p.step, Eigen::VectorXd(p.coded), Eigen::VectorXd(p.actual)));
        py::dict d;
        d["names"] = path_names;
        d["base_factor"] = o.base_factor;
        d["coefficients"] = path.coefficients;
        d["step_coded"] = path.step_coded;
        d["step_actual"] = path.step_actual;
        d["points"] = points;
        return d;
      },
      py::arg("names"), py::arg("is_dummy"), py::arg("coded"), py::arg("response"), py::arg("error"),
      py::arg("n_pooled"), py::arg("pooling_alpha"), py::arg("where"), py::arg("levels"), py::arg("base"),
      py::arg("step"), py::arg("n_steps"), py::arg("direction"));
}

void bind_rsm(py::module_& m) {
  py::class_<Fit>(m, "Fit", "A response-surface fit (coded units), its ANOVA and the backward-elimination steps.")
      .def("to_dict", &fit_dict, "Everything `auger rsm fit --format json` writes, as a dict.")
      .def(
          "equation", [](const Fit& f, bool actual, int digits) { return f.fit.equation(actual, digits); },
          py::arg("actual") = false, py::arg("digits") = 6)
      .def(
          "predict",
          [](const Fit& f, const Eigen::VectorXd& point, bool coded, double confidence) {
            return to_python(
                pipeline::prediction_to_json(stats::predict(f.fit, point, coded, confidence), f.fit.factor_names));
          },
          py::arg("point"), py::arg("coded") = false, py::arg("confidence") = 0.95,
          "Prediction at a point with standard errors, confidence and prediction intervals.")
      .def("optimize", &optimize, py::arg("goal"), py::arg("target"), py::arg("rule"), py::arg("region"),
           py::arg("confidence"))
      .def_property_readonly("factor_names", [](const Fit& f) { return f.fit.factor_names; })
      .def_property_readonly("term_names", [](const Fit& f) { return f.fit.term_names; })
      .def_property_readonly(
          "beta", [](const Fit& f) { return f.fit.beta; }, "coded coefficients, in term order")
      .def_property_readonly("xtx_inverse", [](const Fit& f) { return f.fit.xtx_inverse; })
      .def_property_readonly("fitted", [](const Fit& f) { return f.fit.fitted; })
      .def_property_readonly("residuals", [](const Fit& f) { return f.fit.residuals; })
      .def_property_readonly("leverage", [](const Fit& f) { return f.fit.leverage; })
      .def_property_readonly("rss", [](const Fit& f) { return f.fit.rss; })
      .def_property_readonly("residual_df", [](const Fit& f) { return f.fit.residual_df; });
  m.def("rsm_fit", &rsm_fit, py::arg("factor_names"), py::arg("actual"), py::arg("response"), py::arg("response_name"),
        py::arg("model"), py::arg("backward"), py::arg("coding"), py::arg("sequential"));
}

}  // namespace

void bind_doe_rsm(py::module_& m) {
  bind_design(m);
  bind_screening(m);
  bind_rsm(m);
}

}  // namespace auger::python
