// Two-sided cylindrical shell with a window: closest point by clamping in the surface parameters.
#include "auger/dem/conveyor_walls.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "auger/core/error.hpp"

namespace auger::dem {

ShellCylinderWall::ShellCylinderWall(const Vec3& axis_point, const Vec3& axis, const Vec3& reference_direction,
                                     double radius_m, double axial_min_m, double axial_max_m, int material)
    : Wall(material), axis_point_(axis_point), axis_(normalized_or_zero(axis)), radius_(radius_m),
      axial_min_(axial_min_m), axial_max_(axial_max_m) {
  if (norm2(axis_) == 0.0) throw InputError("shell wall", "zero axis", "give a non-zero axis direction");
  e1_ = normalized_or_zero(reference_direction - axis_ * dot(reference_direction, axis_));
  if (norm2(e1_) == 0.0) {
    throw InputError("shell wall", "reference direction parallel to the axis", "give a direction across the axis");
  }
  e2_ = cross(axis_, e1_);
  if (!(radius_ > 0.0) || !(axial_max_ > axial_min_)) {
    throw InputError("shell wall", "radius " + format_value(radius_) + " m, axial range [" +
                                       format_value(axial_min_) + ", " + format_value(axial_max_) + "] m",
                     "give a positive radius and axial_max > axial_min");
  }
}

void ShellCylinderWall::set_window(double axial_lo_m, double axial_hi_m, double half_angle_rad) {
  if (!(axial_hi_m > axial_lo_m) || !(half_angle_rad > 0.0 && half_angle_rad < std::numbers::pi)) {
    throw InputError("shell wall window", "axial [" + format_value(axial_lo_m) + ", " + format_value(axial_hi_m) +
                                              "] m, half angle " + format_value(half_angle_rad) + " rad",
                     "give hi > lo and a half angle in (0, pi)");
  }
  has_window_ = true;
  window_lo_ = axial_lo_m;
  window_hi_ = axial_hi_m;
  window_half_angle_ = half_angle_rad;
}

Vec3 ShellCylinderWall::surface_point(double s, double theta) const {
  return axis_point_ + axis_ * s + (e1_ * std::cos(theta) + e2_ * std::sin(theta)) * radius_;
}

bool ShellCylinderWall::in_window(double s, double theta) const {
  return has_window_ && s > window_lo_ && s < window_hi_ && std::abs(theta) < window_half_angle_;
}

Vec3 ShellCylinderWall::closest_point(const Vec3& q, double& distance) const {
  const Vec3 d = q - axis_point_;
  const double s = dot(d, axis_);
  const double theta = std::atan2(dot(d, e2_), dot(d, e1_));
  const double sc = std::clamp(s, axial_min_, axial_max_);
  Vec3 best = surface_point(sc, theta);
  if (in_window(sc, theta)) {
    // The unconstrained closest point lies in the opening: the nearest point of the remaining surface is on the
    // window's boundary (its long edges at θ = ±half angle or its ends), the nearest of these candidates.
    const Vec3 candidates[4] = {
        surface_point(sc, window_half_angle_), surface_point(sc, -window_half_angle_),
        surface_point(std::max(window_lo_, axial_min_), theta), surface_point(std::min(window_hi_, axial_max_), theta)};
    const bool usable[4] = {true, true, window_lo_ > axial_min_, window_hi_ < axial_max_};
    double best_d2 = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 4; ++k) {
      if (!usable[k]) continue;
      const double d2 = norm2(q - candidates[k]);
      if (d2 < best_d2) {
        best_d2 = d2;
        best = candidates[k];
      }
    }
  }
  distance = norm(q - best);
  return best;
}

void ShellCylinderWall::find_contacts(const Vec3& centre, double radius, double range,
                                      std::vector<WallContact>& out) const {
  if (!enabled_) return;
  const Vec3 d = centre - axis_point_;
  const double s = dot(d, axis_);
  const double reach = radius + range;
  if (s < axial_min_ - reach || s > axial_max_ + reach) return;
  const Vec3 radial = d - axis_ * s;
  const double r = norm(radial);
  if (std::abs(r - radius_) >= reach) return;
  double distance = 0.0;
  const Vec3 point = closest_point(centre, distance);
  if (distance >= reach) return;
  Vec3 normal = distance > 0.0 ? (centre - point) / distance : Vec3{};
  if (distance == 0.0) normal = r > 0.0 ? radial / (-r) : e1_;
  out.push_back(WallContact{distance, normal, point, Vec3{}, 0});
}

std::string ShellCylinderWall::describe() const {
  std::string s = "cylindrical shell of radius " + format_value(radius_) + " m, axial range [" +
                  format_value(axial_min_) + ", " + format_value(axial_max_) + "] m";
  if (has_window_) {
    s += ", window [" + format_value(window_lo_) + ", " + format_value(window_hi_) + "] m x +-" +
         format_value(window_half_angle_) + " rad";
  }
  if (!enabled_) s += " (disabled)";
  return s;
}

TriangleMesh ShellCylinderWall::tessellate(int angular_segments, int axial_segments) const {
  TriangleMesh mesh;
  const int na = std::max(8, angular_segments), nz = std::max(1, axial_segments);
  for (int k = 0; k <= nz; ++k) {
    const double s = axial_min_ + (axial_max_ - axial_min_) * k / nz;
    for (int j = 0; j < na; ++j) mesh.vertices.push_back(surface_point(s, -std::numbers::pi + 2.0 * std::numbers::pi * j / na));
  }
  for (int k = 0; k < nz; ++k) {
    for (int j = 0; j < na; ++j) {
      const double s_mid = axial_min_ + (axial_max_ - axial_min_) * (k + 0.5) / nz;
      const double theta_mid = -std::numbers::pi + 2.0 * std::numbers::pi * (j + 0.5) / na;
      if (in_window(s_mid, theta_mid)) continue;
      const auto nk = static_cast<std::size_t>(k) * static_cast<std::size_t>(na);
      const std::size_t a = nk + static_cast<std::size_t>(j), b = nk + static_cast<std::size_t>((j + 1) % na);
      const std::size_t c = a + static_cast<std::size_t>(na), e = b + static_cast<std::size_t>(na);
      mesh.triangles.push_back({a, b, e});
      mesh.triangles.push_back({a, e, c});
      mesh.triangle_part.push_back(0);
      mesh.triangle_part.push_back(0);
    }
  }
  return mesh;
}

void append_rectangle(TriangleMesh& mesh, const Vec3& centre, const Vec3& normal, const Vec3& u_axis,
                      double half_u_m, double half_v_m, int part) {
  const Vec3 n = normalized_or_zero(normal);
  const Vec3 u = normalized_or_zero(u_axis - n * dot(u_axis, n));
  const Vec3 v = cross(n, u);
  const std::size_t base = mesh.vertices.size();
  mesh.vertices.push_back(centre - u * half_u_m - v * half_v_m);
  mesh.vertices.push_back(centre + u * half_u_m - v * half_v_m);
  mesh.vertices.push_back(centre + u * half_u_m + v * half_v_m);
  mesh.vertices.push_back(centre - u * half_u_m + v * half_v_m);
  mesh.triangles.push_back({base, base + 1, base + 2});
  mesh.triangles.push_back({base, base + 2, base + 3});
  mesh.triangle_part.push_back(part);
  mesh.triangle_part.push_back(part);
}

}  // namespace auger::dem
