// Closest-point geometry of the simple walls.
#include "auger/dem/walls.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "auger/core/error.hpp"

namespace auger::dem {
namespace {

Vec3 unit(const Vec3& v, const char* what) {
  const double n = norm(v);
  if (!(n > 0.0) || !std::isfinite(n)) {
    throw InputError("wall definition", std::string(what) + " has zero or non-finite length",
                     "give a non-zero direction vector");
  }
  return v / n;
}

/// A unit vector perpendicular to the unit vector `n` (fixed choice, so results are deterministic).
Vec3 perpendicular(const Vec3& n) {
  const Vec3 helper = std::abs(n.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  return normalized_or_zero(helper - n * dot(helper, n));
}

/// Rodrigues' rotation of `v` by the angle |ω|t about ω̂.
Vec3 rotate(const Vec3& v, const Vec3& omega, double time_s) {
  const double rate = norm(omega);
  if (!(rate > 0.0)) return v;
  const Vec3 k = omega / rate;
  const double angle = rate * time_s;
  const double c = std::cos(angle), s = std::sin(angle);
  return v * c + cross(k, v) * s + k * (dot(k, v) * (1.0 - c));
}

void require_finite(const Vec3& v, const char* what) {
  if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z)) {
    throw InputError("wall definition", std::string(what) + " is not finite", "give finite coordinates");
  }
}

std::string vec(const Vec3& v) {
  std::ostringstream s;
  s << "(" << v.x << ", " << v.y << ", " << v.z << ")";
  return s.str();
}

}  // namespace

PlaneWall::PlaneWall(const Vec3& point, const Vec3& normal, int material, const Vec3& velocity)
    : Wall(material), point0_(point), point_(point), normal_(unit(normal, "plane normal")), velocity_(velocity) {}

void PlaneWall::set_time(double time_s) { point_ = point0_ + velocity_ * time_s; }

void PlaneWall::find_contacts(const Vec3& centre, double radius, double range, std::vector<WallContact>& out) const {
  const double distance = dot(centre - point_, normal_);
  if (distance >= radius + range) return;
  out.push_back(WallContact{distance, normal_, centre - normal_ * distance, velocity_, 0});
}

std::string PlaneWall::describe() const {
  return "plane through " + vec(point_) + " with normal " + vec(normal_) + ", velocity " + vec(velocity_) + " m/s";
}

RectangleWall::RectangleWall(const Vec3& centre, const Vec3& normal, const Vec3& u_axis, double half_length_u_m,
                             double half_length_v_m, int material, const Vec3& velocity)
    : Wall(material), centre0_(centre), centre_(centre), normal_(unit(normal, "rectangle normal")),
      velocity_(velocity), half_u_(half_length_u_m), half_v_(half_length_v_m) {
  u_ = unit(u_axis - normal_ * dot(u_axis, normal_), "rectangle u axis (after removing its normal part)");
  v_ = cross(normal_, u_);
  if (!(half_u_ > 0.0) || !(half_v_ > 0.0)) {
    throw InputError("wall definition", "rectangle half-lengths " + format_value(half_u_) + ", " +
                                            format_value(half_v_) + " m",
                     "give positive half-lengths");
  }
}

void RectangleWall::set_time(double time_s) { centre_ = centre0_ + velocity_ * time_s; }

void RectangleWall::find_contacts(const Vec3& centre, double radius, double range,
                                  std::vector<WallContact>& out) const {
  const Vec3 d = centre - centre_;
  const double h = dot(d, normal_);
  if (std::abs(h) >= radius + range) return;
  const double su = std::clamp(dot(d, u_), -half_u_, half_u_);
  const double sv = std::clamp(dot(d, v_), -half_v_, half_v_);
  const Vec3 closest = centre_ + u_ * su + v_ * sv;
  const Vec3 gap = centre - closest;
  const double distance = norm(gap);
  if (distance >= radius + range) return;
  const Vec3 n = distance > 0.0 ? gap / distance : normal_;
  out.push_back(WallContact{distance, n, closest, velocity_, 0});
}

bool RectangleWall::bounding_box(Vec3& lo, Vec3& hi) const {
  if (!(velocity_ == Vec3{})) return false;
  for (int k = 0; k < 3; ++k) {
    const double extent = std::abs(u_[k]) * half_u_ + std::abs(v_[k]) * half_v_;
    lo[k] = centre0_[k] - extent;
    hi[k] = centre0_[k] + extent;
  }
  return true;
}

std::string RectangleWall::describe() const {
  return "rectangle centred at " + vec(centre_) + " with normal " + vec(normal_) + ", half-lengths " +
         format_value(half_u_) + " x " + format_value(half_v_) + " m, velocity " + vec(velocity_) + " m/s";
}

CylinderWall::CylinderWall(const Vec3& axis_point, const Vec3& axis, double radius_m, double axial_min_m,
                           double axial_max_m, bool inside, int material, double angular_velocity_rad_s)
    : Wall(material), axis_point_(axis_point), axis_(unit(axis, "cylinder axis")), radius_(radius_m),
      axial_min_(axial_min_m), axial_max_(axial_max_m), inside_(inside), omega_(angular_velocity_rad_s) {
  if (!(radius_ > 0.0) || !(axial_max_ > axial_min_)) {
    throw InputError("wall definition", "cylinder radius " + format_value(radius_) + " m, axial range [" +
                                            format_value(axial_min_) + ", " + format_value(axial_max_) + "] m",
                     "give a positive radius and axial_max > axial_min");
  }
}

void CylinderWall::find_contacts(const Vec3& centre, double radius, double range,
                                 std::vector<WallContact>& out) const {
  const Vec3 d = centre - axis_point_;
  const double axial = dot(d, axis_);
  if (axial < axial_min_ || axial > axial_max_) return;
  const Vec3 radial = d - axis_ * axial;
  const double r = norm(radial);
  if (!(r > 0.0)) return;  // on the axis: no defined normal (inside: far from the surface unless R > radius)
  const Vec3 outward = radial / r;
  const double distance = inside_ ? radius_ - r : r - radius_;
  if (distance >= radius + range) return;
  const Vec3 point = axis_point_ + axis_ * axial + outward * radius_;
  const Vec3 velocity = cross(axis_ * omega_, point - axis_point_);
  out.push_back(WallContact{distance, inside_ ? -outward : outward, point, velocity, 0});
}

std::string CylinderWall::describe() const {
  return std::string(inside_ ? "tube" : "shaft") + " of radius " + format_value(radius_) + " m along " + vec(axis_) +
         " through " + vec(axis_point_) + ", axial range [" + format_value(axial_min_) + ", " +
         format_value(axial_max_) + "] m, " + format_value(omega_) + " rad/s";
}

// ---------------------------------------------------------------------------------------------------- annulus

AnnulusWall::AnnulusWall(const Vec3& centre, const Vec3& normal, double inner_radius_m, double outer_radius_m,
                         int material, const Vec3& velocity, double angular_velocity_rad_s)
    : Wall(material), centre0_(centre), centre_(centre), normal_(unit(normal, "annulus normal")),
      velocity_(velocity), inner_(inner_radius_m), outer_(outer_radius_m), omega_(angular_velocity_rad_s) {
  require_finite(centre, "annulus centre");
  require_finite(velocity, "annulus velocity");
  if (!(inner_ >= 0.0) || !std::isfinite(inner_)) {
    throw InputError("wall definition", "annulus inner radius " + format_value(inner_) + " m",
                     "give an inner radius >= 0 (0 makes a disc)");
  }
  if (!(outer_ > inner_) || !std::isfinite(outer_)) {
    throw InputError("wall definition",
                     "annulus outer radius " + format_value(outer_) + " m is not larger than the inner radius " +
                         format_value(inner_) + " m",
                     "give 0 <= inner radius < outer radius");
  }
  if (!std::isfinite(omega_)) {
    throw InputError("wall definition", "annulus angular velocity " + format_value(omega_) + " rad/s",
                     "give a finite angular velocity");
  }
  in_plane_ = perpendicular(normal_);
}

void AnnulusWall::set_time(double time_s) { centre_ = centre0_ + velocity_ * time_s; }

void AnnulusWall::find_contacts(const Vec3& centre, double radius, double range,
                                std::vector<WallContact>& out) const {
  const Vec3 d = centre - centre_;
  const double height = dot(d, normal_);
  if (std::abs(height) >= radius + range) return;
  const Vec3 radial = d - normal_ * height;
  const double rho = norm(radial);
  // On the axis of a ring every rim point is equally close; the fixed in-plane direction picks one.
  const Vec3 outward = rho > 0.0 ? radial / rho : in_plane_;
  const Vec3 point = centre_ + outward * std::clamp(rho, inner_, outer_);
  const Vec3 gap = centre - point;
  const double distance = norm(gap);
  if (distance >= radius + range) return;
  const Vec3 n = distance > 0.0 ? gap / distance : (height < 0.0 ? -normal_ : normal_);
  const Vec3 velocity = velocity_ + cross(normal_ * omega_, point - centre_);
  out.push_back(WallContact{distance, n, point, velocity, 0});
}

std::string AnnulusWall::describe() const {
  return std::string(inner_ > 0.0 ? "annulus" : "disc") + " centred at " + vec(centre_) + " with normal " +
         vec(normal_) + ", radii " + format_value(inner_) + " to " + format_value(outer_) + " m, velocity " +
         vec(velocity_) + " m/s, " + format_value(omega_) + " rad/s";
}

// ------------------------------------------------------------------------------------------------------- cone

ConeWall::ConeWall(const Vec3& axis_point, const Vec3& axis, double half_angle_rad, double small_radius_m,
                   double large_radius_m, bool inside, int material, double angular_velocity_rad_s)
    : Wall(material), axis_point_(axis_point), axis_(unit(axis, "cone axis")), half_angle_(half_angle_rad),
      small_radius_(small_radius_m), large_radius_(large_radius_m), length_(0.0), inside_(inside),
      omega_(angular_velocity_rad_s) {
  require_finite(axis_point, "cone axis point");
  if (!(half_angle_ > 0.0 && half_angle_ < 0.5 * std::numbers::pi)) {
    throw InputError("wall definition",
                     "cone half-angle " + format_value(half_angle_) + " rad (" +
                         format_value(half_angle_ * 180.0 / std::numbers::pi) + " deg) is outside (0, 90) deg",
                     "give a half-angle strictly between 0 and pi/2 rad (use CylinderWall for 0, AnnulusWall "
                     "for 90 deg)");
  }
  if (!(small_radius_ >= 0.0) || !std::isfinite(small_radius_)) {
    throw InputError("wall definition", "cone small radius " + format_value(small_radius_) + " m",
                     "give a small-end radius >= 0 (0 is a sharp apex)");
  }
  if (!(large_radius_ > small_radius_) || !std::isfinite(large_radius_)) {
    throw InputError("wall definition",
                     "cone large radius " + format_value(large_radius_) + " m is not larger than the small radius " +
                         format_value(small_radius_) + " m",
                     "give 0 <= small radius < large radius");
  }
  if (!std::isfinite(omega_)) {
    throw InputError("wall definition", "cone angular velocity " + format_value(omega_) + " rad/s",
                     "give a finite angular velocity");
  }
  length_ = (large_radius_ - small_radius_) / std::tan(half_angle_);
  sin_half_angle_ = std::sin(half_angle_);
  cos_half_angle_ = std::cos(half_angle_);
  in_plane_ = perpendicular(axis_);
}

void ConeWall::find_contacts(const Vec3& centre, double radius, double range, std::vector<WallContact>& out) const {
  // Work in the meridian half-plane of the centre, coordinates (ρ, z): the surface of revolution is closest
  // where its generator, the segment A = (r_small, 0) → B = (r_large, L), is closest to (ρ, z).
  const Vec3 d = centre - axis_point_;
  const double z = dot(d, axis_);
  const Vec3 radial = d - axis_ * z;
  const double rho = norm(radial);
  const Vec3 outward = rho > 0.0 ? radial / rho : in_plane_;
  const double sin_a = sin_half_angle_, cos_a = cos_half_angle_;
  const double segment = (large_radius_ - small_radius_) / sin_a;  // generator length
  const double rel_rho = rho - small_radius_;
  const double along = rel_rho * sin_a + z * cos_a;                 // (P − A)·τ, τ = (sin α, cos α)
  // Surface normal on the particle side: towards the axis (inside) = (−cos α, sin α), else its opposite.
  const double side = inside_ ? 1.0 : -1.0;
  const double m_rho = -cos_a * side, m_z = sin_a * side;
  const double offset = rel_rho * m_rho + z * m_z;  // signed distance from the generator line
  const double t = std::clamp(along, 0.0, segment);
  const double q_rho = small_radius_ + t * sin_a, q_z = t * cos_a;
  double distance = 0.0, n_rho = m_rho, n_z = m_z;
  if (offset >= 0.0) {
    const double g_rho = rho - q_rho, g_z = z - q_z;
    distance = std::hypot(g_rho, g_z);
    if (distance > 0.0) {
      n_rho = g_rho / distance;
      n_z = g_z / distance;
    }
  } else {
    if (along < 0.0 || along > segment) return;  // behind the surface and beyond a rim: not this wall's side
    distance = offset;
  }
  if (distance >= radius + range) return;
  const Vec3 point = axis_point_ + axis_ * q_z + outward * q_rho;
  const Vec3 normal = outward * n_rho + axis_ * n_z;
  const Vec3 velocity = cross(axis_ * omega_, point - axis_point_);
  out.push_back(WallContact{distance, normal, point, velocity, 0});
}

std::string ConeWall::describe() const {
  return std::string(inside_ ? "hopper cone" : "conical insert") + " from " + vec(axis_point_) + " along " +
         vec(axis_) + ", half-angle " + format_value(half_angle_ * 180.0 / std::numbers::pi) + " deg, radii " +
         format_value(small_radius_) + " to " + format_value(large_radius_) + " m over " + format_value(length_) +
         " m, " + format_value(omega_) + " rad/s";
}

// -------------------------------------------------------------------------------------------------------- box

BoxWall::BoxWall(const Vec3& centre, const Vec3& u_axis, const Vec3& v_axis, const Vec3& half_extents_m,
                 bool inside, int material, unsigned faces, const Vec3& velocity, const Vec3& angular_velocity)
    : Wall(material), centre0_(centre), centre_(centre), half_(half_extents_m), velocity_(velocity),
      omega_(angular_velocity), inside_(inside), faces_(faces) {
  require_finite(centre, "box centre");
  require_finite(velocity, "box velocity");
  require_finite(angular_velocity, "box angular velocity");
  const Vec3 u = unit(u_axis, "box u axis");
  const Vec3 v = unit(v_axis - u * dot(v_axis, u), "box v axis (after removing its u part)");
  axes0_ = {u, v, cross(u, v)};
  axes_ = axes0_;
  for (int axis = 0; axis < 3; ++axis) {
    if (!(half_[axis] > 0.0) || !std::isfinite(half_[axis])) {
      throw InputError("wall definition",
                       "box half-extent " + std::to_string(axis) + " is " + format_value(half_[axis]) + " m",
                       "give three positive half-extents");
    }
  }
  if (faces_ == 0u || faces_ > all_faces) {
    throw InputError("wall definition", "box face mask " + std::to_string(faces_),
                     "give a mask of 1 to 63 (bit k = face k: -u, +u, -v, +v, -w, +w)");
  }
  if (!inside_ && faces_ != all_faces) {
    throw InputError("wall definition", "solid box with face mask " + std::to_string(faces_),
                     "a solid obstacle (inside = false) has all six faces; open faces are for containers");
  }
}

void BoxWall::set_time(double time_s) {
  centre_ = centre0_ + velocity_ * time_s;
  for (int axis = 0; axis < 3; ++axis) axes_[axis] = rotate(axes0_[axis], omega_, time_s);
}

void BoxWall::find_contacts(const Vec3& centre, double radius, double range, std::vector<WallContact>& out) const {
  const Vec3 d = centre - centre_;
  const std::array<double, 3> q{dot(d, axes_[0]), dot(d, axes_[1]), dot(d, axes_[2])};
  const double reach = radius + range;
  auto to_world = [&](const std::array<double, 3>& local) {
    return centre_ + axes_[0] * local[0] + axes_[1] * local[1] + axes_[2] * local[2];
  };
  if (inside_) {
    for (int face = 0; face < 6; ++face) {
      if (((faces_ >> face) & 1u) == 0u) continue;
      const int axis = face / 2;
      const double sign = face % 2 == 1 ? 1.0 : -1.0;
      const double plane_distance = half_[axis] - sign * q[axis];  // > 0 inside the slab of this face
      if (plane_distance >= reach) continue;
      std::array<double, 3> local = q;
      local[axis] = sign * half_[axis];
      bool clamped = false;
      for (int other = 0; other < 3; ++other) {
        if (other == axis) continue;
        const double c = std::clamp(q[other], -half_[other], half_[other]);
        clamped = clamped || c != q[other];
        local[other] = c;
      }
      const Vec3 inward = axes_[axis] * (-sign);
      const Vec3 point = to_world(local);
      double distance = plane_distance;
      Vec3 normal = inward;
      if (plane_distance >= 0.0) {
        if (clamped) {  // beyond the face's edge (an open box's rim): distance to the edge
          const Vec3 gap = centre - point;
          distance = norm(gap);
          if (distance > 0.0) normal = gap / distance;
        }
      } else if (clamped) {
        continue;  // behind this face and beyond its edge: outside the container
      }
      if (distance >= reach) continue;
      out.push_back(WallContact{distance, normal, point, velocity_ + cross(omega_, point - centre_), face});
    }
    return;
  }
  // Solid obstacle: clamp into the box; a centre inside the solid leaves through the nearest face.
  std::array<double, 3> local{};
  bool outside = false;
  for (int axis = 0; axis < 3; ++axis) {
    local[axis] = std::clamp(q[axis], -half_[axis], half_[axis]);
    outside = outside || local[axis] != q[axis];
  }
  double distance = 0.0;
  Vec3 normal;
  if (outside) {
    const Vec3 point = to_world(local);
    const Vec3 gap = centre - point;
    distance = norm(gap);
    if (distance >= reach) return;
    normal = gap / distance;
    out.push_back(WallContact{distance, normal, point, velocity_ + cross(omega_, point - centre_), 0});
    return;
  }
  int nearest = 0;
  double depth = half_[0] - std::abs(q[0]);
  for (int axis = 1; axis < 3; ++axis) {
    const double depth_axis = half_[axis] - std::abs(q[axis]);
    if (depth_axis < depth) {
      depth = depth_axis;
      nearest = axis;
    }
  }
  const double sign = q[nearest] < 0.0 ? -1.0 : 1.0;
  local = q;
  local[nearest] = sign * half_[nearest];
  const Vec3 point = to_world(local);
  distance = -depth;
  normal = axes_[nearest] * sign;
  out.push_back(WallContact{distance, normal, point, velocity_ + cross(omega_, point - centre_), 0});
}

std::string BoxWall::describe() const {
  return std::string(inside_ ? "box container" : "solid box") + " centred at " + vec(centre_) + ", axes " +
         vec(axes_[0]) + " " + vec(axes_[1]) + ", half-extents " + vec(half_) + " m, face mask " +
         std::to_string(faces_) + ", velocity " + vec(velocity_) + " m/s, angular velocity " + vec(omega_) +
         " rad/s";
}

}  // namespace auger::dem
