#pragma once
// Time scales of a reduced-model transient: how long an empty screw takes to deliver, how long a speed step takes
// to settle, and the plug transit time of the conveyor they are judged against.
#include <vector>

#include "auger/reduced/simulation.hpp"

namespace auger::reduced {

/// Length of the conveying section L - L_f (m): the closed tube between the hopper's feed section and the discharge.
double conveying_length_m(const ScrewGeometry& geometry);

/// Plug transit time (L - L_f) / (p n) in s: a plug carried one pitch per revolution (volumetric efficiency 1,
/// the fastest the flight can carry it) from the end of the feed section to the discharge. 0 when the feed section
/// reaches the discharge (no conveying section).
double plug_transit_time_s(const ScrewGeometry& geometry, double speed_rpm);

struct SegmentTimeScales {
  double start_time_s = 0.0;       ///< when the segment's speed starts
  double speed_rpm = 0.0;
  double initial_outflow_kg_s = 0.0;  ///< outflow just before the segment starts (the first output for t = 0)
  double final_outflow_kg_s = 0.0;    ///< outflow at the last output of the segment
  /// First time (s, absolute) at which the outflow has covered half of the change from initial to final, linearly
  /// interpolated between outputs; NaN when the outflow does not change.
  double half_change_time_s = 0.0;
  /// Settling time after the segment start (s): from then on the outflow stays within `band` of the change
  /// |final - initial| around the final value (the "2 % settling time" for band 0.02); NaN when it does not change.
  double settling_time_s = 0.0;
  double plug_transit_time_s = 0.0;  ///< plug_transit_time_s at this segment's speed
};

/// One entry per schedule segment that the trajectory reaches (the last segment ends at the trajectory's end).
/// Throws InputError when band is not in (0, 1) or the trajectory is empty.
std::vector<SegmentTimeScales> transient_time_scales(const ScrewGeometry& geometry, const SpeedSchedule& schedule,
                                                     const Trajectory& trajectory, double band = 0.02);

}  // namespace auger::reduced
