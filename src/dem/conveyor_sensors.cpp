// Crossing counter, holdup, axial velocity, torque and the mass ledger of a conveyor run.
#include "auger/dem/conveyor_sensors.hpp"

#include <cmath>
#include <string>

#include "auger/core/error.hpp"

namespace auger::dem {

CrossingCounter::CrossingCounter(const Vec3& point, const Vec3& normal, double period_m, const Annulus& annulus)
    : point_(point), normal_(normalized_or_zero(normal)), period_(period_m), annulus_(annulus) {
  if (norm2(normal_) == 0.0) throw InputError("crossing counter", "zero plane normal", "give a non-zero normal");
  if (period_m < 0.0) throw InputError("crossing counter", "period " + format_value(period_m) + " m", "give >= 0");
  annulus_.axis = normalized_or_zero(annulus_.axis);
}

void CrossingCounter::forget(std::uint32_t id) {
  if (id < tracked_.size()) tracked_[id] = 0;
}

void CrossingCounter::update(const ParticleArrays& particles, const std::vector<unsigned char>* active_by_id) {
  const std::size_t n = particles.size();
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t id = particles.id[i];
    if (id >= last_.size()) {
      last_.resize(id + 1);
      tracked_.resize(id + 1, 0);
    }
    const bool active = active_by_id == nullptr || (id < active_by_id->size() && (*active_by_id)[id] != 0);
    const Vec3& x = particles.position_m[i];
    if (!active) {
      tracked_[id] = 0;
      continue;
    }
    if (!tracked_[id]) {
      tracked_[id] = 1;
      last_[id] = x;
      continue;
    }
    Vec3 d = x - last_[id];
    double dn = dot(d, normal_);
    if (period_ > 0.0) {  // displacement by the minimum image along the normal (positions are wrapped)
      const double shift = period_ * std::nearbyint(dn / period_);
      d -= normal_ * shift;
      dn -= shift;
    }
    const double s_old = dot(last_[id] - point_, normal_);
    const double s_new = s_old + dn;
    std::int64_t crossings = 0;
    if (period_ > 0.0) {
      crossings = static_cast<std::int64_t>(std::floor(s_new / period_)) -
                  static_cast<std::int64_t>(std::floor(s_old / period_));
    } else {
      crossings = (s_old < 0.0 && s_new >= 0.0) ? 1 : ((s_old >= 0.0 && s_new < 0.0) ? -1 : 0);
    }
    last_[id] = x;
    if (crossings == 0) continue;
    if (annulus_.r_max_m > 0.0) {
      const Vec3 mid = last_[id] - d * 0.5 - annulus_.axis_point;
      const Vec3 radial = mid - annulus_.axis * dot(mid, annulus_.axis);
      const double r = norm(radial);
      if (r < annulus_.r_min_m || r > annulus_.r_max_m) continue;
    }
    const double m = particles.mass_kg[i];
    if (crossings > 0) {
      forward_count_ += crossings;
      forward_mass_ += m * static_cast<double>(crossings);
      window_forward_ += m * static_cast<double>(crossings);
    } else {
      backward_count_ -= crossings;
      backward_mass_ -= m * static_cast<double>(crossings);
      window_backward_ -= m * static_cast<double>(crossings);
    }
  }
}

CrossingCounter::Window CrossingCounter::take_window() {
  Window w{window_forward_, window_backward_};
  window_forward_ = window_backward_ = 0.0;
  return w;
}

namespace {
bool is_active(const ParticleArrays& p, std::size_t i, const std::vector<unsigned char>* active_by_id) {
  if (active_by_id == nullptr) return true;
  const std::uint32_t id = p.id[i];
  return id < active_by_id->size() && (*active_by_id)[id] != 0;
}
}  // namespace

std::vector<double> axial_holdup_kg(const ParticleArrays& particles, const Vec3& origin, const Vec3& axis,
                                    double start_m, double width_m, std::size_t bins,
                                    const std::vector<unsigned char>* active_by_id) {
  if (!(width_m > 0.0)) throw InputError("axial holdup", "bin width " + format_value(width_m) + " m", "give > 0");
  std::vector<double> mass(bins, 0.0);
  for (std::size_t i = 0; i < particles.size(); ++i) {
    if (!is_active(particles, i, active_by_id)) continue;
    const double s = (dot(particles.position_m[i] - origin, axis) - start_m) / width_m;
    if (s < 0.0) continue;
    const auto k = static_cast<std::size_t>(s);
    if (k < bins) mass[k] += particles.mass_kg[i];
  }
  return mass;
}

double mass_weighted_axial_velocity(const ParticleArrays& particles, const Vec3& origin, const Vec3& axis,
                                    double lo_m, double hi_m, const std::vector<unsigned char>* active_by_id) {
  double mv = 0.0, m = 0.0;
  for (std::size_t i = 0; i < particles.size(); ++i) {
    if (!is_active(particles, i, active_by_id)) continue;
    const double s = dot(particles.position_m[i] - origin, axis);
    if (s < lo_m || s > hi_m) continue;
    mv += particles.mass_kg[i] * dot(particles.velocity_m_s[i], axis);
    m += particles.mass_kg[i];
  }
  return m > 0.0 ? mv / m : 0.0;
}

double axial_torque_nm(const WallLoad& load, const Vec3& axis_point, const Vec3& axis) {
  return dot(load.torque_about_origin_nm - cross(axis_point, load.force_n), axis);
}

void MassLedger::check(std::int64_t in_system_count, double in_system_mass_kg, double time_s) const {
  ++checks_;
  const std::int64_t count_gap = inserted_count_ - (in_system_count + discharged_count_);
  const double mass_gap = inserted_mass_ - (in_system_mass_kg + discharged_mass_);
  if (count_gap != 0 || std::abs(mass_gap) > 1e-12 * std::max(inserted_mass_, 1e-300)) {
    throw ModelError("mass balance broken at t = " + format_value(time_s) + " s: inserted " +
                     std::to_string(inserted_count_) + " particles (" + format_value(inserted_mass_) +
                     " kg), in system " + std::to_string(in_system_count) + " (" + format_value(in_system_mass_kg) +
                     " kg), discharged " + std::to_string(discharged_count_) + " (" +
                     format_value(discharged_mass_) + " kg); this is a bug in the conveyor driver, please report");
  }
}

CrossingCounter::State CrossingCounter::state() const {
  State s;
  s.last = last_;
  s.tracked = tracked_;
  s.forward_count = forward_count_;
  s.backward_count = backward_count_;
  s.forward_mass = forward_mass_;
  s.backward_mass = backward_mass_;
  s.window_forward = window_forward_;
  s.window_backward = window_backward_;
  return s;
}

void CrossingCounter::restore(const State& s) {
  last_ = s.last;
  tracked_ = s.tracked;
  forward_count_ = s.forward_count;
  backward_count_ = s.backward_count;
  forward_mass_ = s.forward_mass;
  backward_mass_ = s.backward_mass;
  window_forward_ = s.window_forward;
  window_backward_ = s.window_backward;
}

}  // namespace auger::dem
