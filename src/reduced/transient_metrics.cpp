#include "auger/reduced/transient_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

#include "auger/core/error.hpp"
#include "auger/core/units.hpp"

namespace auger::reduced {

namespace {

constexpr double not_a_number = std::numeric_limits<double>::quiet_NaN();

// Output indices [first, last] of the trajectory that belong to the segment [start, end).
struct IndexRange {
  std::size_t first = 0, last = 0;
  bool empty = true;
};

IndexRange outputs_in(const Trajectory& tr, double start, double end, bool last_segment) {
  IndexRange r;
  for (std::size_t i = 0; i < tr.time_s.size(); ++i) {
    const double t = tr.time_s[i];
    if (t < start || (!last_segment && t >= end)) continue;
    if (r.empty) r.first = i;
    r.last = i;
    r.empty = false;
  }
  return r;
}

// First time the outflow crosses `level` going from `from` towards it, interpolated between outputs.
double first_crossing(const Trajectory& tr, const IndexRange& r, double from, double level) {
  const double sign = level >= from ? 1.0 : -1.0;
  for (std::size_t i = r.first; i <= r.last; ++i) {
    const double f = tr.outflow_kg_s[i];
    if (sign * (f - level) < 0.0) continue;
    if (i == r.first) return tr.time_s[i];
    const double f0 = tr.outflow_kg_s[i - 1], t0 = tr.time_s[i - 1];
    const double w = (level - f0) / (f - f0);
    return t0 + w * (tr.time_s[i] - t0);
  }
  return not_a_number;
}

// Settling time after `start`: the last output outside the band, plus the interpolated exit from it.
double settling_time(const Trajectory& tr, const IndexRange& r, double start, double final_value, double half_width) {
  std::size_t last_outside = r.last + 1;
  for (std::size_t i = r.first; i <= r.last; ++i)
    if (std::abs(tr.outflow_kg_s[i] - final_value) > half_width) last_outside = i;
  if (last_outside == r.last + 1) return 0.0;  // inside the band from the segment start
  if (last_outside == r.last) return not_a_number;
  const std::size_t i = last_outside;
  const double f0 = tr.outflow_kg_s[i], f1 = tr.outflow_kg_s[i + 1];
  const double edge = final_value + (f0 > final_value ? half_width : -half_width);
  const double w = (edge - f0) / (f1 - f0);
  return tr.time_s[i] + w * (tr.time_s[i + 1] - tr.time_s[i]) - start;
}

}  // namespace

double conveying_length_m(const ScrewGeometry& geometry) {
  return std::max(0.0, geometry.screw_length_m - geometry.feed_length_m);
}

double plug_transit_time_s(const ScrewGeometry& geometry, double speed_rpm) {
  const double rev_per_s = units::rpm_to_rev_s(speed_rpm);
  if (!(rev_per_s > 0.0)) return std::numeric_limits<double>::infinity();
  return conveying_length_m(geometry) / (geometry.pitch_m * rev_per_s);
}

std::vector<SegmentTimeScales> transient_time_scales(const ScrewGeometry& geometry, const SpeedSchedule& schedule,
                                                     const Trajectory& tr, double band) {
  if (!(band > 0.0 && band < 1.0))
    throw InputError("transient time scales", "settling band " + format_value(band) + " is not in (0, 1)",
                     "use e.g. 0.02 for the 2 % settling time");
  if (tr.time_s.empty())
    throw InputError("transient time scales", "the trajectory has no outputs", "simulate for a positive duration");
  std::vector<SegmentTimeScales> out;
  const std::size_t segments = schedule.start_times_s.size();
  for (std::size_t s = 0; s < segments; ++s) {
    const double start = s == 0 ? 0.0 : schedule.start_times_s[s];
    const bool last = s + 1 == segments;
    const double end = last ? std::numeric_limits<double>::infinity() : schedule.start_times_s[s + 1];
    const IndexRange r = outputs_in(tr, start, end, last);
    if (r.empty) break;
    SegmentTimeScales m;
    m.start_time_s = start;
    m.speed_rpm = schedule.speeds_rpm[s];
    // The flow before the change: the previous segment's last output (the output at a step's instant already has
    // the new speed); the first output for the start-up.
    m.initial_outflow_kg_s = r.first > 0 ? tr.outflow_kg_s[r.first - 1] : tr.outflow_kg_s[r.first];
    m.final_outflow_kg_s = tr.outflow_kg_s[r.last];
    m.plug_transit_time_s = plug_transit_time_s(geometry, m.speed_rpm);
    const double change = m.final_outflow_kg_s - m.initial_outflow_kg_s;
    if (change == 0.0) {
      m.half_change_time_s = not_a_number;
      m.settling_time_s = not_a_number;
    } else {
      m.half_change_time_s = first_crossing(tr, r, m.initial_outflow_kg_s, m.initial_outflow_kg_s + 0.5 * change);
      m.settling_time_s = settling_time(tr, r, start, m.final_outflow_kg_s, band * std::abs(change));
    }
    out.push_back(m);
  }
  return out;
}

}  // namespace auger::reduced
