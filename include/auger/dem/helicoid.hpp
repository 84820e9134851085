#pragma once
// The rotating screw of a screw conveyor as an analytic DEM wall: a helicoid flight of finite axial thickness
// (1..4 starts, either hand, finite length) on a cylindrical shaft, rotating about its axis. Closest points are
// exact (no tessellation): the flight is the sweep of its meridional rectangle [r_shaft, r_outer] × [−t/2, t/2]
// along the helix, so the distance from a point is a one-dimensional minimisation over the helix angle, solved per
// turn by a convex/concave splitting of the objective and a bracketed Newton iteration (see docs/screw-geometry.md).
//
// Conventions (SI inside):
//  * `pitch_m` is the LEAD of each flight: the axial advance of one flight per revolution. With N starts the axial
//    spacing between adjacent flights is pitch/N. (CEMA-style: a double-flighted screw has two full-pitch flights.)
//  * The flight thickness `flight_thickness_m` is measured ALONG THE AXIS: the flight occupies the points whose axial
//    offset from the helicoidal mid-surface is at most t/2. The thickness normal to the face is t·cos(λ(r)), λ the
//    local helix angle, tan λ = pitch/(2πr).
//  * Right-handed: the flight advances along +axis when it turns counter-clockwise about +axis (right-hand rule).
//  * The solid flight spans axially exactly [flight_start_m, flight_end_m]: its mid-surface runs from start + t/2 to
//    end − t/2 and it is cut at both ends by a meridional half-plane (a flat rectangular end face).
//  * Rotation: angle θ about +axis (right-hand rule), θ(t) = initial angle + ω t, ω = 2π·speed_rpm/60 (the sign of
//    speed_rpm gives the sense). A body point at θ = 0 is rotated by θ in the lab.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "auger/dem/vec3.hpp"
#include "auger/dem/wall.hpp"

namespace auger::dem {

enum class Handedness { Right, Left };

/// Geometry of the screw (flight + shaft), in its body frame at angle 0.
struct HelicoidGeometry {
  double pitch_m = 0.1;                   ///< lead of each flight (axial advance per revolution) [m]
  double shaft_diameter_m = 0.035;        ///< shaft outer diameter d = flight inner diameter [m]
  double flight_outer_diameter_m = 0.12;  ///< flight outer diameter D [m]
  double flight_thickness_m = 0.003;      ///< axial thickness t of the flight [m]
  double flight_start_m = 0.0;            ///< axial position where the flight solid begins [m]
  double flight_end_m = 1.0;              ///< axial position where the flight solid ends [m]
  Handedness handedness = Handedness::Right;
  int starts = 1;                         ///< number of flights (starts), 1..4, equally spaced by 2π/starts
  double phase_rad = 0.0;                 ///< body angle of start 0's leading end face (at flight_start_m) [rad]
  double shaft_start_m = 0.0;             ///< axial extent of the shaft; must cover the flight [m]
  double shaft_end_m = 1.0;
  bool shaft_end_caps = true;             ///< flat discs at the shaft ends are contact surfaces
  Vec3 axis_origin{0.0, 0.0, 0.0};        ///< a point on the rotation axis; axial positions are measured from it [m]
  Vec3 axis_direction{1.0, 0.0, 0.0};     ///< rotation axis (normalised internally); default the x axis
  Vec3 reference_direction{0.0, 1.0, 0.0};  ///< body angle 0 direction (made perpendicular to the axis)

  /// The reference study's conveyor (Jingu Co.; see models/geometries/study_conveyor.toml): pitch 0.1 m, shaft
  /// 0.035 m, flight 0.12 m, 1.0 m long, one right-handed start; thickness 0.003 m and length are our choices.
  static HelicoidGeometry study_conveyor();
};

/// Which part of the screw surface a closest point lies on.
enum class ScrewFeature {
  FlightFace,      ///< a helicoidal face (side of the flight), interior of the face
  FlightRim,       ///< the outer cylindrical band at the outer radius (edges included)
  FlightRoot,      ///< the inner band at the shaft radius (buried in the shaft when a shaft is present)
  FlightEndFace,   ///< the flat end face at the start or end of a finite flight (its edges included)
  Shaft,           ///< the shaft's cylindrical surface
  ShaftCap,        ///< a shaft end disc
};

/// The closest point of a surface to a query point q: q = point + signed_distance · normal.
struct SurfacePoint {
  Vec3 point;                    ///< closest surface point [m]
  Vec3 normal;                   ///< unit outward normal at `point`, from the solid towards q
  double signed_distance = 0.0;  ///< > 0 outside the solid, < 0 inside [m]
  ScrewFeature feature = ScrewFeature::FlightFace;
  int start = -1;                ///< flight start index (0..starts−1), −1 for the shaft
  double helix_angle_rad = 0.0;  ///< helix parameter u ∈ [0, Φ] of the flight cross-section holding `point`
  bool above = true;             ///< flight: q is on the +axis side of the mid-surface there (axial offset >= 0)
};

/// A triangle surface (vertices + index triples, counter-clockwise seen from outside) for VTK output.
struct TriangleMesh {
  std::vector<Vec3> vertices;
  std::vector<std::array<std::size_t, 3>> triangles;
  std::vector<int> triangle_part;  ///< per triangle: 0 = shaft, 1 + k = flight of start k (for colouring)
};

/// The rotating screw: geometry queries and the DEM `Wall` implementation.
/// Patch numbers of `find_contacts`: 0 = shaft; 1 + 2·start + (0 if the sphere is on the flight's +axis side,
/// 1 otherwise) for the flight, so that a sphere wedged between two turns gets two histories.
class HelicoidScrew final : public Wall {
 public:
  /// Throws InputError on impossible geometry (non-positive sizes, D <= d, starts outside 1..4, flights that
  /// overlap (t >= pitch/starts), a flight shorter than its thickness, a shaft that does not cover the flight,
  /// a zero axis or a reference direction parallel to it).
  HelicoidScrew(const HelicoidGeometry& geometry, double speed_rpm, double initial_angle_rad = 0.0, int material = 0);

  const HelicoidGeometry& geometry() const noexcept { return geometry_; }
  double speed_rpm() const noexcept { return speed_rpm_; }
  double omega_rad_s() const noexcept { return omega_rad_s_; }
  double angle_rad() const noexcept { return angle_rad_; }
  /// Sets the current rotation angle directly [rad].
  void set_angle(double angle_rad) noexcept { angle_rad_ = angle_rad; }
  /// angle = initial angle + ω·time.
  void set_time(double time_s) override { angle_rad_ = initial_angle_rad_ + omega_rad_s_ * time_s; }
  /// A rigid turn about the axis: no surface point moves faster than |ω| times the flight's outer radius.
  double surface_speed_bound_m_s() const override {
    return std::abs(omega_rad_s_) * 0.5 * geometry_.flight_outer_diameter_m;
  }
  /// The cylinder of the flight's outer radius over the flight and the shaft, whatever the angle.
  bool bounding_box(Vec3& lo, Vec3& hi) const override {
    cylinder_bounding_box(geometry_.axis_origin, axis_, std::min(geometry_.flight_start_m, geometry_.shaft_start_m),
                          std::max(geometry_.flight_end_m, geometry_.shaft_end_m),
                          0.5 * std::max(geometry_.flight_outer_diameter_m, geometry_.shaft_diameter_m), lo, hi);
    return true;
  }
  /// The screw turns rigidly about its axis: rolling resistance uses the spin relative to it.
  Vec3 angular_velocity_rad_s() const override { return axis_ * omega_rad_s_; }

  /// Exact closest point of the flight solid (all starts; faces, rim, root band, end faces and their edges).
  /// Inside the flight the signed distance is minus the depth to the nearest flight boundary; `root_exposed`
  /// false skips the root band then (it is glued to the shaft).
  SurfacePoint closest_point_flight(const Vec3& q, bool root_exposed = true) const;
  /// Exact closest point of the flight of one start.
  SurfacePoint closest_point_flight_start(const Vec3& q, int start, bool root_exposed = true) const;
  /// Exact closest point of the shaft (a solid cylinder with caps, or the lateral surface only without caps).
  SurfacePoint closest_point_shaft(const Vec3& q) const;
  /// The nearer of flight and shaft.
  SurfacePoint closest_point(const Vec3& q) const;
  /// A lower bound on the distance from q to the flight solid of one start [m], never above the exact distance
  /// (0 inside the flight), computed without a trigonometric library call. `find_contacts` skips a start whose
  /// bound is beyond the sphere's reach: the far majority of spheres in a conveyor.
  double flight_distance_lower_bound(const Vec3& q, int start) const;

  /// Every screw surface point with signed distance < radius + range from a sphere centre: the shaft (at most one)
  /// and, per start, one point per flight turn within reach (the local minima of the distance), so a sphere in a
  /// concave corner or between two close turns gets every contact. Appends to `out`; does not allocate when `out`
  /// has capacity.
  void find_contacts(const Vec3& centre, double radius, double range, std::vector<WallContact>& out) const override;
  std::string describe() const override;

  /// Velocity of the screw material at a point, v = ω × (point − axis) [m/s].
  Vec3 surface_velocity(const Vec3& point) const;
  /// Rotation axis (unit) and origin.
  const Vec3& axis() const noexcept { return axis_; }

  /// Signed speed [r/min] that makes a flight of hand `handedness` convey towards `direction` (+1: +axis,
  /// −1: −axis) at |speed_rpm|. A flight of hand χ (+1 right, −1 left) turning at ω moves its faces, seen at a
  /// fixed lab angle, at ds/dt = −χ·pitch·ω/2π, so it conveys towards sign(−χω)·axis.
  static double signed_speed_rpm(Handedness handedness, double speed_rpm, int direction);
  /// +1 when this screw moves material towards +axis, −1 towards −axis, 0 at rest.
  int conveying_direction() const noexcept;

  /// Total helix angle Φ swept by each start's mid-surface [rad] (= 2π(length − t)/pitch).
  double helix_span_rad() const noexcept { return span_rad_; }
  /// Volume of the flight solid, all starts: starts · t · Φ · (R² − r²)/2 [m³].
  double flight_volume_m3() const;
  /// Flight volume per lead (one pitch of axial length) of an infinitely long screw: starts · t · π(R² − r²) [m³].
  double flight_volume_per_pitch_m3() const;
  /// Free volume between the flights per pitch of axial length inside the flight diameter:
  /// A·p − flight volume per pitch, A = π/4 (D² − d²) [m³].
  double free_volume_per_pitch_m3() const;

  /// Triangles of flight (closed, all starts) and shaft at the current angle. `segments_per_turn` (>= 8) sets the
  /// angular resolution, `radial_segments` (>= 1) the divisions across the flight width.
  TriangleMesh tessellate(int segments_per_turn = 64, int radial_segments = 4) const;

 private:
  struct Query;  // a point in the rotating body's cylindrical coordinates
  Query to_body(const Vec3& q) const;
  SurfacePoint shaft_point(const Query& q) const;
  Vec3 from_body(double axial_m, double radius_m, double body_angle_rad) const;
  // Lower bound of the distance to start k's flight from the point at axial s, lab-frame transverse coordinates
  // (x1, x2) along (e1, e2) and radius r (see flight_distance_lower_bound): its square is max(radial_sq, num/den).
  struct FlightBound {
    double radial_sq, num, den;
  };
  FlightBound flight_bound(double s, double x1, double x2, double r, int k) const;
  // The exact part of find_contacts for the starts in the bit set `near_starts` and the shaft.
  void find_contacts_exact(const Vec3& centre, double reach, unsigned near_starts,
                           std::vector<WallContact>& out) const;

  HelicoidGeometry geometry_;
  double speed_rpm_ = 0.0, omega_rad_s_ = 0.0, initial_angle_rad_ = 0.0, angle_rad_ = 0.0;
  Vec3 axis_, e1_, e2_;  // orthonormal lab frame of the body at angle 0
  double r_shaft_ = 0.0, r_outer_ = 0.0, half_thickness_ = 0.0, lead_per_rad_ = 0.0;  // b = χ·pitch/(2π)
  double chirality_ = 1.0;  // +1 right-handed, −1 left
  double mid_start_m_ = 0.0, span_rad_ = 0.0;
  // For flight_bound: 1/b, τ = (t/2)/|b| and each start's phase.
  double inv_lead_per_rad_ = 0.0, half_thickness_rad_ = 0.0;
  std::array<double, 4> start_phase_rad_{};
};

}  // namespace auger::dem
