#pragma once
// Walls of the conveyor set-up that the engine's simple walls do not cover: a two-sided thin cylindrical shell
// (a tube or container that particles may also meet from outside, e.g. after spilling over the rim) with an
// optional rectangular window (the inlet opening under the hopper), which can be switched off between steps
// (the pouring collar of the fill-and-scrape test).
#include <string>
#include <vector>

#include "auger/dem/helicoid.hpp"
#include "auger/dem/wall.hpp"

namespace auger::dem {

/// Zero-thickness cylindrical shell of radius R around the unit axis through `axis_point`, axial extent
/// [axial_min, axial_max], both sides solid, its rim edges rounded by the closest point. Body angle 0 is
/// `reference_direction` (made perpendicular to the axis); angles grow right-handed about the axis.
class ShellCylinderWall final : public Wall {
 public:
  ShellCylinderWall(const Vec3& axis_point, const Vec3& axis, const Vec3& reference_direction, double radius_m,
                    double axial_min_m, double axial_max_m, int material);
  /// Cuts a window: axial range [lo, hi], body angles |θ| < half_angle about the reference direction.
  void set_window(double axial_lo_m, double axial_hi_m, double half_angle_rad);
  /// A disabled wall reports no contacts (toggle between steps only).
  void set_enabled(bool enabled) noexcept { enabled_ = enabled; }
  bool enabled() const noexcept { return enabled_; }
  void find_contacts(const Vec3& centre, double radius, double range, std::vector<WallContact>& out) const override;
  bool bounding_box(Vec3& lo, Vec3& hi) const override {
    cylinder_bounding_box(axis_point_, axis_, axial_min_, axial_max_, radius_, lo, hi);
    return true;
  }
  std::string describe() const override;
  /// Closest point of the shell surface to q (window excluded) and its distance.
  Vec3 closest_point(const Vec3& q, double& distance) const;
  /// Triangles of the shell (window left open) for VTK.
  TriangleMesh tessellate(int angular_segments = 48, int axial_segments = 8) const;

 private:
  Vec3 surface_point(double axial_m, double angle_rad) const;
  bool in_window(double axial_m, double angle_rad) const;
  Vec3 axis_point_, axis_, e1_, e2_;
  double radius_, axial_min_, axial_max_;
  bool has_window_ = false;
  double window_lo_ = 0.0, window_hi_ = 0.0, window_half_angle_ = 0.0;
  bool enabled_ = true;
};

/// Appends a rectangle (centre, unit normal, in-plane axis u, half-lengths) as two triangles to a mesh.
void append_rectangle(TriangleMesh& mesh, const Vec3& centre, const Vec3& normal, const Vec3& u_axis,
                      double half_u_m, double half_v_m, int part);

}  // namespace auger::dem
