#pragma once
// Triangle surfaces of a conveyor's screw and tube within a stated chord tolerance, for export to other DEM codes
// (ASCII STL, `auger dem export-stl`). Every vertex lies on the analytic surface; every point of a triangle lies
// within the tolerance of it (the bound is derived in screw_surface.cpp and checked by tests/dem/test_screw_surface);
// triangles are counter-clockwise seen from outside the solid, so their normals point out of it: out of the flight
// and the shaft, towards the axis for the tube (whose solid lies beyond its radius).
#include "auger/dem/helicoid.hpp"
#include "auger/dem/vec3.hpp"

namespace auger::dem {

/// Flight (both faces, rim and the two end faces of every start, thickness included; the root band, glued to the
/// shaft, left out) and shaft (side and, with caps, its end discs) at the screw's current angle. triangle_part: 0
/// shaft, 1 + k flight of start k. Throws InputError for a tolerance that is not positive and finite or so fine that
/// the mesh would exceed `max_triangles`. With period_m > 0 (a whole number of leads) the grid repeats every
/// period along the axis (a whole number of steps per turn from the flight's start, shaft stations at multiples of
/// period/k from the axis origin), so that keep_one_period gives a mesh that tiles a periodic domain.
TriangleMesh triangulate_screw(const HelicoidScrew& screw, double chord_tolerance_m, double period_m = 0.0,
                               std::size_t max_triangles = 20'000'000);

/// The inner surface of a tube of radius `radius_m` about the unit `axis` through `axis_origin`, axial range
/// [axial_min_m, axial_max_m], normals towards the axis. With half_window_rad > 0 the window of body angles
/// |θ| < half_window_rad about `reference_direction` over [window_min_m, window_max_m] is left open (the full
/// conveyor's inlet). triangle_part 0. Throws InputError as triangulate_screw and for an empty range.
struct TubeSurface {
  Vec3 axis_origin{0.0, 0.0, 0.0};
  Vec3 axis{1.0, 0.0, 0.0};
  Vec3 reference_direction{0.0, 0.0, 1.0};
  double radius_m = 0.065;
  double axial_min_m = 0.0, axial_max_m = 0.1;
  double half_window_rad = 0.0;
  double window_min_m = 0.0, window_max_m = 0.0;
  double period_m = 0.0;  ///< > 0 (no window): axial stations at multiples of period/k, see triangulate_screw
};
TriangleMesh triangulate_tube(const TubeSurface& tube, double chord_tolerance_m,
                              std::size_t max_triangles = 20'000'000);

/// The triangles whose centroid's axial coordinate (from `axis_origin` along `axis`) lies in [0, period_m), with
/// the vertices they use: one period of a mesh made with that period (for a code that keeps mesh elements by
/// centroid and images them across periodic boundaries, e.g. LIGGGHTS). Throws InputError for a period <= 0.
TriangleMesh keep_one_period(const TriangleMesh& mesh, const Vec3& axis_origin, const Vec3& axis, double period_m);

/// Angular step [rad] whose chord on a circle of radius `radius_m` stays within `tolerance_m` (sagitta
/// r (1 − cos(Δ/2)) <= tolerance), as the number of equal steps over `angle_rad`.
std::size_t angular_segments(double radius_m, double angle_rad, double tolerance_m);

}  // namespace auger::dem
