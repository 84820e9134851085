#pragma once
// Transient runs of the compartment model: start-up of an empty screw, piecewise-constant speed schedules,
// steady-state detection by root finding (CVODE), on the OdeIntegrator interface.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "auger/reduced/compartment_model.hpp"
#include "auger/reduced/ode_integrator.hpp"

namespace auger::reduced {

/// A user event: a zero crossing of g(t, y) in the given direction (+1 rising, -1 falling, 0 both), located by
/// CVODE's root finder, e.g. "discharged mass reaches 5 kg" or "outflow reaches 90 % of the steady flow".
struct SimulationEvent {
  std::string name;
  std::function<double(double t, const ConstVectorRef& y)> g;
  int direction = 0;
};

struct EventOccurrence {
  std::string name;
  double time_s = 0.0;
  int direction = 0;  ///< +1 rising, -1 falling
};

struct SimulationOptions {
  double end_time_s = 60.0;
  double output_interval_s = 0.1;
  OdeIntegratorOptions integrator{};
  /// Steady state is declared when sum_i |dm_i/dt| <= steady_state_relative_rate * F_out (see
  /// CompartmentModel::steady_state_indicator): the holdup changes by less than this fraction of the throughput.
  double steady_state_relative_rate = 1e-4;
  /// Stop once the last schedule segment has reached steady state.
  bool stop_at_steady_state = false;
  /// Initial state (size cells + 2); empty screw when not given.
  std::optional<Eigen::VectorXd> initial_state;
  /// Forward sensitivities (CVODES) of the trajectory with respect to these parameters; none when empty.
  /// The initial state is taken as independent of them.
  std::vector<SensitivityParameter> sensitivity_parameters;
  /// Extra events to locate; each occurrence is recorded (and an output row written at it).
  std::vector<SimulationEvent> events;
};

struct Trajectory {
  std::vector<double> time_s, speed_rpm, outflow_kg_s, intake_kg_s, holdup_kg, inserted_kg, discharged_kg;
  std::vector<Eigen::VectorXd> states;  ///< full state at each output time
  /// With sensitivity_parameters: d(outflow)/dp_j and the state sensitivities dy/dp (size x n_p) at each output.
  std::vector<Eigen::VectorXd> outflow_sensitivity;
  std::vector<Eigen::MatrixXd> state_sensitivities;
  /// Per schedule segment: time at which steady state was first detected, NaN when not reached in that segment.
  std::vector<double> steady_state_time_s;
  std::vector<EventOccurrence> events;  ///< in time order
  IntegratorStatistics statistics;
};

/// Integrates from t = 0 (CVODE BDF with the banded analytic Jacobian unless options say otherwise). The solver is
/// restarted at every speed change, so discontinuities are never stepped across.
Trajectory simulate(const ReducedModelParameters& parameters, const SpeedSchedule& schedule,
                    const SimulationOptions& options = {});

}  // namespace auger::reduced
