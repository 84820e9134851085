#pragma once
// Wall interface of the DEM engine. Every rigid boundary (planes, tubes, scraper blades, the rotating helicoid
// screw) implements `Wall`: given one sphere it reports the surface points close to it. The engine calls
// `find_contacts` once per wall per particle (virtual dispatch per wall and particle, never per particle pair),
// turns each reported point into a sphere–wall contact (wall radius and mass infinite) and keeps the contact's
// history keyed by (particle id, wall index, patch).
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "auger/dem/vec3.hpp"

namespace auger::dem {

/// One point of a wall near a sphere.
struct WallContact {
  /// Signed distance from the sphere centre to the wall surface along `normal` [m]; the overlap is
  /// radius − distance (positive when touching). May be negative when the centre is behind the surface.
  double distance = 0.0;
  /// Unit normal at `point`, pointing from the wall towards the sphere centre.
  Vec3 normal;
  /// Closest point of the wall surface to the sphere centre [m].
  Vec3 point;
  /// Velocity of the wall material at `point` [m/s] (rotation and translation of the wall included).
  Vec3 velocity;
  /// Which part of the wall this is (face, edge, flight side, ...). Distinct contacts of one sphere with one
  /// wall must carry distinct patch numbers so their tangential histories stay apart; 0 for simple walls.
  int patch = 0;
};

/// A rigid boundary. Implementations must be thread-safe for concurrent `find_contacts` calls
/// (the engine calls it from OpenMP threads); `set_time` is called from one thread between steps.
class Wall {
 public:
  explicit Wall(int material = 0) : material_id_(material) {}
  virtual ~Wall() = default;
  Wall(const Wall&) = default;
  Wall& operator=(const Wall&) = default;

  /// Index of the wall's material in the simulation's material table.
  int material_id() const noexcept { return material_id_; }
  void set_material_id(int material) noexcept { material_id_ = material; }

  /// Moves the wall to its configuration at time `time_s` [s] (rotating screw, moving blade). Walls that do not
  /// move ignore it. Called once before every force evaluation.
  virtual void set_time(double time_s) { (void)time_s; }

  /// Appends to `out` every wall point with distance < radius + range from the sphere at `centre` (radius
  /// `radius` [m]); `range` >= 0 is the extra reach the contact law needs (JKR break-off separation). Must not
  /// clear `out`; must not allocate once `out` has grown to its working capacity.
  virtual void find_contacts(const Vec3& centre, double radius, double range, std::vector<WallContact>& out) const = 0;

  /// Angular velocity of the rigid wall [rad/s] (ω·axis for a rotating screw or tube; zero by default). The
  /// engine subtracts it from the particle's spin in rolling resistance, so a sphere carried round by a rotating
  /// wall without rolling on it feels no rolling torque. Queried once per wall per force evaluation.
  virtual Vec3 angular_velocity_rad_s() const { return {}; }

  /// True when the wall's surface never moves (it may spin about an axis it is symmetric about, as a tube or a
  /// disc turning in place) and its contacts never switch on or off: the engine then searches it only for the
  /// particles that were within reach at the last neighbour-list build. False (the safe default) for walls that
  /// move, deform or can be enabled between steps.
  virtual bool surface_fixed() const { return false; }

  /// An upper bound of the speed of every surface point [m/s], for a rigid wall whose motion is known in advance and
  /// whose contacts never switch on or off (a screw turning at a constant speed). Finite: the engine searches it, as
  /// a fixed surface, only for the particles within reach at the last list build, and rebuilds the list before the
  /// surface can have moved half a skin. Infinite (the default): searched for every particle at every step.
  virtual double surface_speed_bound_m_s() const {
    return surface_fixed() ? 0.0 : std::numeric_limits<double>::infinity();
  }

  /// An axis-aligned box holding every surface point the wall can have at any time; false when none is known (the
  /// default). The engine skips the wall, without calling find_contacts, for a sphere farther than its reach from
  /// the box when it builds the near-wall masks.
  virtual bool bounding_box(Vec3& lo, Vec3& hi) const {
    (void)lo;
    (void)hi;
    return false;
  }

  /// One line naming the wall and its parameters, for logs and error messages.
  virtual std::string describe() const = 0;

 private:
  int material_id_ = 0;
};

/// The axis-aligned box of a cylinder of radius `radius_m` about the unit `axis` through `axis_point`, between axial
/// coordinates a0 <= a1: the end centres extended by R·sqrt(1 − axis_k²) along each coordinate k (the extent of a
/// disc of radius R normal to the axis), for Wall::bounding_box.
inline void cylinder_bounding_box(const Vec3& axis_point, const Vec3& axis, double a0, double a1, double radius_m,
                                  Vec3& lo, Vec3& hi) {
  const Vec3 e0 = axis_point + axis * a0, e1 = axis_point + axis * a1;
  for (int k = 0; k < 3; ++k) {
    const double extent = radius_m * std::sqrt(std::max(0.0, 1.0 - axis[k] * axis[k]));
    lo[k] = std::min(e0[k], e1[k]) - extent;
    hi[k] = std::max(e0[k], e1[k]) + extent;
  }
}

}  // namespace auger::dem
