#include "auger/reduced/simulation.hpp"

#include <cmath>
#include <limits>
#include <string>

#include "auger/core/error.hpp"

namespace auger::reduced {

Trajectory simulate(const ReducedModelParameters& parameters, const SpeedSchedule& schedule,
                    const SimulationOptions& options) {
  if (!(options.end_time_s > 0) || !(options.output_interval_s > 0)) {
    throw InputError("simulate",
                     "end time " + format_value(options.end_time_s) + " s, output interval " +
                         format_value(options.output_interval_s) + " s",
                     "give an end time and an output interval > 0");
  }
  if (!(options.steady_state_relative_rate > 0)) {
    throw InputError("simulate", "steady_state_relative_rate = " + format_value(options.steady_state_relative_rate),
                     "give a relative rate > 0, e.g. 1e-4");
  }
  CompartmentModel model(parameters, schedule);
  model.set_sensitivity_parameters(options.sensitivity_parameters);
  const bool sensitivities = !options.sensitivity_parameters.empty();
  Eigen::VectorXd y = options.initial_state.value_or(model.empty_state());
  if (y.size() != model.size()) {
    throw InputError("simulate", "initial state has " + std::to_string(y.size()) + " entries, the model " +
                                     std::to_string(model.size()) + " (cells + 2)",
                     "pass a state of size cell_count() + 2");
  }

  Trajectory out;
  auto integrator = make_cvode_integrator(options.integrator);
  auto integrator_sensitivities = [&integrator]() -> Eigen::MatrixXd { return integrator->sensitivities(); };
  auto record = [&](double t, const Eigen::VectorXd& state) {
    out.time_s.push_back(t);
    out.speed_rpm.push_back(schedule.speed_rpm_at(t));
    out.outflow_kg_s.push_back(model.outflow_kg_s(t, state));
    out.intake_kg_s.push_back(model.intake_kg_s(t, state));
    out.holdup_kg.push_back(model.holdup_kg(state));
    out.inserted_kg.push_back(state[CompartmentModel::inserted_index()]);
    out.discharged_kg.push_back(state[model.discharged_index()]);
    out.states.push_back(state);
    if (sensitivities) {
      out.state_sensitivities.push_back(integrator_sensitivities());
      out.outflow_sensitivity.push_back(model.outflow_gradient(t, state, out.state_sensitivities.back()));
    }
  };

  const double relative_rate = options.steady_state_relative_rate;
  for (const SimulationEvent& e : options.events) {
    if (!e.g || e.direction < -1 || e.direction > 1) {
      throw InputError("simulate: event '" + e.name + "'", "has no function or direction " + std::to_string(e.direction),
                       "give g(t, y) and direction -1, 0 or +1");
    }
  }
  const int root_count = 1 + static_cast<int>(options.events.size());
  integrator->set_root_functions(root_count, [&model, &options, relative_rate](double t, const ConstVectorRef& state,
                                                                               VectorRef g) {
    g[0] = model.steady_state_indicator(t, state, relative_rate);
    for (std::size_t i = 0; i < options.events.size(); ++i) g[static_cast<Eigen::Index>(1 + i)] = options.events[i].g(t, state);
  });
  integrator->init(model, 0.0, y);
  if (sensitivities) integrator->enable_sensitivities(Eigen::MatrixXd::Zero(model.size(), model.parameter_count()));
  record(0.0, y);

  const std::size_t segments = schedule.start_times_s.size();
  out.steady_state_time_s.assign(segments, std::numeric_limits<double>::quiet_NaN());
  double next_output = options.output_interval_s;
  bool stop = false;
  for (std::size_t seg = 0; seg < segments && !stop; ++seg) {
    const double seg_start = seg == 0 ? 0.0 : schedule.start_times_s[seg];
    if (seg_start >= options.end_time_s) break;
    const double seg_end =
        seg + 1 < segments ? std::min(schedule.start_times_s[seg + 1], options.end_time_s) : options.end_time_s;
    if (seg > 0) integrator->reinit(seg_start, integrator->state());
    // Already steady at the start of the segment (e.g. a speed change too small to matter)?
    if (model.steady_state_indicator(seg_start + 1e-12, integrator->state(), relative_rate) >= 0.0 &&
        model.outflow_kg_s(seg_start, integrator->state()) > 0.0) {
      out.steady_state_time_s[seg] = seg_start;
    }
    while (integrator->time() < seg_end) {
      if (!std::isnan(out.steady_state_time_s[seg]) && options.stop_at_steady_state && seg + 1 == segments) {
        stop = true;
        break;
      }
      const double target = std::min(next_output, seg_end);
      const AdvanceResult step = integrator->advance_to(target);
      if (step.root_found) {
        bool wanted = false;
        // Steady state: only upward crossings (becoming steady) count, once per segment.
        if (step.root_directions[0] > 0 && std::isnan(out.steady_state_time_s[seg])) {
          out.steady_state_time_s[seg] = step.time_s;
          wanted = true;
        }
        for (std::size_t i = 0; i < options.events.size(); ++i) {
          const int d = step.root_directions[1 + i];
          if (d != 0 && (options.events[i].direction == 0 || options.events[i].direction == d)) {
            out.events.push_back({options.events[i].name, step.time_s, d});
            wanted = true;
          }
        }
        if (wanted) record(step.time_s, integrator->state());
        continue;
      }
      if (step.time_s >= next_output * (1 - 1e-12)) {
        record(step.time_s, integrator->state());
        next_output += options.output_interval_s;
      } else if (step.time_s >= seg_end) {
        record(step.time_s, integrator->state());  // segment boundary between output times
      }
    }
  }
  out.statistics = integrator->statistics();
  return out;
}

}  // namespace auger::reduced
