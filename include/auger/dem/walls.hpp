#pragma once
// Simple walls: infinite plane, finite rectangle (a scraper blade when it moves), tube (inside or outside of a
// finite cylinder, optionally rotating about its axis), annulus/disc, cone frustum (hopper), box (container or
// solid obstacle).
#include <array>
#include <string>
#include <vector>

#include "auger/dem/wall.hpp"

namespace auger::dem {

/// One-sided infinite plane through `point` with unit `normal` pointing into the domain, translating at a
/// constant `velocity` (position at time t: point + velocity·t).
class PlaneWall final : public Wall {
 public:
  PlaneWall(const Vec3& point, const Vec3& normal, int material, const Vec3& velocity = {});
  void set_time(double time_s) override;
  bool surface_fixed() const override { return velocity_ == Vec3{}; }
  void find_contacts(const Vec3& centre, double radius, double range, std::vector<WallContact>& out) const override;
  std::string describe() const override;

 private:
  Vec3 point0_, point_, normal_, velocity_;
};

/// Two-sided finite rectangle: centre, unit normal, in-plane unit axis `u` (v = normal × u), half-lengths
/// along u and v, translating at a constant velocity. Edges and corners are handled by the closest point.
class RectangleWall final : public Wall {
 public:
  RectangleWall(const Vec3& centre, const Vec3& normal, const Vec3& u_axis, double half_length_u_m,
                double half_length_v_m, int material, const Vec3& velocity = {});
  void set_time(double time_s) override;
  bool surface_fixed() const override { return velocity_ == Vec3{}; }
  void find_contacts(const Vec3& centre, double radius, double range, std::vector<WallContact>& out) const override;
  /// The rectangle's own box (corners centre ± u·half_u ± v·half_v) while it does not translate.
  bool bounding_box(Vec3& lo, Vec3& hi) const override;
  std::string describe() const override;

 private:
  Vec3 centre0_, centre_, normal_, u_, v_, velocity_;
  double half_u_, half_v_;
};

/// Finite cylinder of radius R between axial coordinates [axial_min, axial_max] along the unit axis through
/// `axis_point`, without end caps (add planes). `inside` = true: a tube holding the particles (normal points
/// to the axis); false: a shaft (normal points away from the axis). Rotates at `angular_velocity_rad_s`
/// about the axis (right-handed); the surface velocity is ω·axis × r.
class CylinderWall final : public Wall {
 public:
  CylinderWall(const Vec3& axis_point, const Vec3& axis, double radius_m, double axial_min_m, double axial_max_m,
               bool inside, int material, double angular_velocity_rad_s = 0.0);
  Vec3 angular_velocity_rad_s() const override { return axis_ * omega_; }
  bool surface_fixed() const override { return true; }  // spinning about its own axis leaves it in place
  void find_contacts(const Vec3& centre, double radius, double range, std::vector<WallContact>& out) const override;
  bool bounding_box(Vec3& lo, Vec3& hi) const override {
    cylinder_bounding_box(axis_point_, axis_, axial_min_, axial_max_, radius_, lo, hi);
    return true;
  }
  std::string describe() const override;

 private:
  Vec3 axis_point_, axis_;
  double radius_, axial_min_, axial_max_;
  bool inside_;
  double omega_;
};

/// Two-sided flat ring (annulus) of inner radius `inner_radius_m` >= 0 and outer radius > inner around `centre`,
/// in the plane with unit `normal`; inner radius 0 is a disc. Translates at a constant `velocity` (centre at
/// time t: centre + velocity·t) and spins at `angular_velocity_rad_s` about the normal through its centre
/// (surface velocity velocity + ω·normal × r). The closest point is exact on the faces and on both rims.
class AnnulusWall final : public Wall {
 public:
  AnnulusWall(const Vec3& centre, const Vec3& normal, double inner_radius_m, double outer_radius_m, int material,
              const Vec3& velocity = {}, double angular_velocity_rad_s = 0.0);
  void set_time(double time_s) override;
  Vec3 angular_velocity_rad_s() const override { return normal_ * omega_; }
  bool surface_fixed() const override { return velocity_ == Vec3{}; }  // spin about the normal: in place
  void find_contacts(const Vec3& centre, double radius, double range, std::vector<WallContact>& out) const override;
  std::string describe() const override;

 private:
  Vec3 centre0_, centre_, normal_, in_plane_, velocity_;
  double inner_, outer_, omega_;
};

/// Lateral surface of a truncated cone (frustum), the hopper shape, without caps (add AnnulusWall discs). The
/// small end (radius `small_radius_m` >= 0; 0 = a sharp apex) is centred at `axis_point`; the surface widens
/// along the unit `axis` with half-angle `half_angle_rad` in (0, π/2) up to `large_radius_m` > small radius, at
/// axial distance (large − small)/tan(half-angle). `inside` = true: a hopper holding the particles (normal
/// points towards the axis); false: a conical insert seen from outside. Rotates at `angular_velocity_rad_s`
/// about the axis. One-sided: a centre on the far side of the surface is reported (negative distance) only
/// while its projection falls between the rims; the rims themselves are exact closest points.
class ConeWall final : public Wall {
 public:
  ConeWall(const Vec3& axis_point, const Vec3& axis, double half_angle_rad, double small_radius_m,
           double large_radius_m, bool inside, int material, double angular_velocity_rad_s = 0.0);
  Vec3 angular_velocity_rad_s() const override { return axis_ * omega_; }
  bool surface_fixed() const override { return true; }  // spinning about its own axis leaves it in place
  void find_contacts(const Vec3& centre, double radius, double range, std::vector<WallContact>& out) const override;
  std::string describe() const override;
  /// Axial distance between the small and the large rim [m].
  double length_m() const noexcept { return length_; }

 private:
  Vec3 axis_point_, axis_, in_plane_;
  double half_angle_, small_radius_, large_radius_, length_;
  double sin_half_angle_ = 0.0, cos_half_angle_ = 1.0;
  bool inside_;
  double omega_;
};

/// Box of half-extents `half_extents_m` (all > 0) along the orthonormal axes (u, v, u × v) through `centre`
/// (u is `u_axis`; v is `v_axis` with its u part removed; give (1,0,0), (0,1,0) for an axis-aligned box).
/// `inside` = true: a container; each present face is a separate contact (patch = face index 0..5 for
/// −u, +u, −v, +v, −w, +w), so a sphere in a corner touches three faces. `faces` is a bit mask of the faces
/// present (bit k = face k; default all six, e.g. 0b011111 is a box open at +w). `inside` = false: a solid
/// obstacle (all faces), exact closest point on faces, edges and corners (patch 0).
/// The box translates at `velocity` and rotates about its (moving) centre at the constant angular velocity
/// `angular_velocity_rad_s` (axes at time t: rotated by |ω|t about ω̂); surface velocity v + ω × r.
class BoxWall final : public Wall {
 public:
  static constexpr unsigned all_faces = 0b111111u;
  BoxWall(const Vec3& centre, const Vec3& u_axis, const Vec3& v_axis, const Vec3& half_extents_m, bool inside,
          int material, unsigned faces = all_faces, const Vec3& velocity = {},
          const Vec3& angular_velocity_rad_s = {});
  void set_time(double time_s) override;
  Vec3 angular_velocity_rad_s() const override { return omega_; }
  bool surface_fixed() const override { return velocity_ == Vec3{} && omega_ == Vec3{}; }
  void find_contacts(const Vec3& centre, double radius, double range, std::vector<WallContact>& out) const override;
  std::string describe() const override;
  /// Current centre and axes (after set_time).
  const Vec3& centre() const noexcept { return centre_; }
  const std::array<Vec3, 3>& axes() const noexcept { return axes_; }

 private:
  Vec3 centre0_, centre_;
  std::array<Vec3, 3> axes0_, axes_;
  Vec3 half_, velocity_, omega_;
  bool inside_;
  unsigned faces_;
};

}  // namespace auger::dem
