#pragma once
// The reference study's screw-conveyor experiment on the DEM engine, in two forms:
//  * full conveyor: a feed hopper above the inlet opening of the tube over the feed section, a particle factory
//    that keeps the top of the hopper supplied, the rotating helicoid screw in the tube, an open discharge end with
//    the mass-flow sensor plane, and removal of the particles that have left the tube;
//  * periodic slice: one (or a few) pitches of an infinitely long conveyor, periodic along the axis, filled to a
//    prescribed fill level (Owen & Cleary, Powder Technol. 193 (2009) 274–288), for fast transport studies.
// Measured per time window: mass flow (sensor crossings per direction), holdup and fill ratio per pitch, mass-
// weighted mean axial velocity, back-flow through the clearance annulus, screw torque and power; per particle the
// residence time; at every output step the mass balance inserted = in system + discharged (exact). Steady means
// (conveyor_statistics.hpp): the periodic slice uses MSER-5 truncation and batch means of the samples; the full
// conveyor, whose discharge pulsates once per revolution, uses revolution-synchronous cycle means (MSER on the
// per-revolution means, batches of whole revolutions).
//
// Conventions: the screw axis is +x through the origin (x = 0 is the start of the flight), gravity −z, the hopper
// opening is on top (+z). A particle that leaves the system (past the discharge end or below the tube) counts as
// discharged at once and is deleted from the engine (Simulation::remove_particles) at the next sample window,
// feed or checkpoint; until then it is excluded from every measurement. The full conveyor can start pre-filled
// (ConveyorCase::prefill_fill_level): the conveying pitches at a given fill, the feed section and the hopper
// charged.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "auger/dem/contact_model.hpp"
#include "auger/dem/conveyor_sensors.hpp"
#include "auger/dem/conveyor_statistics.hpp"
#include "auger/dem/helicoid.hpp"
#include "auger/dem/particles.hpp"

namespace auger {
class ProgressSink;  // auger/core/progress.hpp
}

namespace auger::dem {

class ShellCylinderWall;  // auger/dem/conveyor_walls.hpp

enum class ConveyorMode { periodic, full };

/// Spheres of one material with radii uniform in [radius_min, radius_max].
struct ParticleSpec {
  double radius_min_m = 0.0025;
  double radius_max_m = 0.0025;
  Material material{"particles", 1500.0, 5e6, 0.3};
};

/// Materials and coefficients of the particle–particle and particle–wall contacts (screw, tube and hopper share
/// the wall material).
struct ContactSpec {
  Material wall_material{"steel", 7800.0, 5e6, 0.3};
  InteractionProperties particle_particle;
  InteractionProperties particle_wall;
  ContactModelChoice model;
};

struct HopperSpec {
  double width_m = 0.12;          ///< across the axis (y); at most the tube inner diameter
  double height_m = 0.2;          ///< above the intersection of its side walls with the tube
  double feed_interval_s = 0.02;  ///< the factory tops up the hopper this often
  std::size_t max_per_feed = 400; ///< particles added per top-up at most
  /// Powder level the factory holds: fraction of height_m, measured as the level of the hopper's powder mass at
  /// the loose bulk density (hopper_level). Each top-up fills the space from that level up to this one.
  double level_fraction = 0.9;
};

/// Largest periodic fill_level accepted (the case schema and the driver's check share it): above 1 a pitch holds
/// the powder denser than its loose bulk density, as a hopper-fed conveyor's does.
inline constexpr double kMaxPeriodicFillLevel = 1.5;

struct ConveyorCase {
  std::string name = "conveyor";
  ConveyorMode mode = ConveyorMode::periodic;
  HelicoidGeometry screw = HelicoidGeometry::study_conveyor();
  double tube_inner_diameter_m = 0.13;
  double tube_start_m = 0.0;     ///< full mode: the inlet end plate is here
  double tube_end_m = 1.0;       ///< full mode: the open discharge end and the mass-flow sensor plane
  double feed_length_m = 0.5;    ///< full mode: the inlet opening spans [tube_start, tube_start + feed_length]
  double speed_rpm = 100.0;      ///< magnitude; the sign follows from the hand and the conveying direction
  int conveying_direction = 1;   ///< +1: towards +x, −1: towards −x (periodic mode only)
  HopperSpec hopper;
  int periodic_pitches = 1;      ///< periodic mode: domain length = pitches × lead
  double fill_level = 0.4;       ///< periodic mode: bulk volume (mass / ρ_bulk) / free volume between flights
  /// Full mode: at t = 0 the conveying pitches [tube_start + feed_length, tube_end] hold spheres at this fill
  /// ratio (holdup / (ρ_bulk · free volume), the quantity FlowSample::fill_ratio measures), placed bottom-up on a
  /// jittered FCC lattice clear of flights, shaft, tube and each other, and the feed section and the hopper are
  /// charged with the same lattice up to the factory's band. 0: the empty start (the factory alone fills).
  double prefill_fill_level = 0.0;
  ParticleSpec particles;
  ContactSpec contacts;
  double bulk_density_kg_m3 = 500.13;  ///< of the bulk (from the fill-and-scrape calibration): fill ratio = holdup / (ρ_b V_free)
  double duration_s = 1.0;
  /// Full conveyor: when the run's revolution-synchronous steady-state analysis leaves fewer steady revolutions
  /// than this after its MSER cut, the run goes on by the missing revolutions (and again) up to max_duration_s.
  /// 0: the run stops at duration_s.
  double min_steady_revolutions = 0.0;
  double max_duration_s = 0.0;         ///< cap of the extension (0: 2 × duration_s)
  double sample_interval_s = 0.01;     ///< time window of the flow samples
  double output_interval_s = 0.05;     ///< mass-balance check, progress line, frame (when asked)
  double rayleigh_fraction = 0.2;
  double time_step_s = 0.0;            ///< 0: automatic
  std::uint64_t seed = 1;
  std::size_t batches = 10;            ///< batch means
  double confidence = 0.95;
};

/// One time window of the measurements (window averages; mass flow positive along the conveying direction).
struct FlowSample {
  double time_s = 0.0;                ///< end of the window
  double mass_flow_kg_s = 0.0;        ///< net, through the sensor (full) / Σ m v·a / L (periodic)
  double forward_kg_s = 0.0;          ///< sensor crossings along the conveying direction
  double backward_kg_s = 0.0;         ///< sensor crossings against it
  double backflow_kg_s = 0.0;         ///< net flow against the conveying direction through the clearance annulus
  double axial_velocity_m_s = 0.0;    ///< mass-weighted, along the conveying direction
  double holdup_kg = 0.0;             ///< in the measured section
  double fill_ratio = 0.0;            ///< holdup / (ρ_b · free volume of the measured section)
  double load_torque_nm = 0.0;        ///< torque of the particles on the screw about +axis
  double drive_power_w = 0.0;         ///< −load torque · ω (power the drive delivers)
  double kinetic_energy_j = 0.0;      ///< translational + rotational, of the particles in the system, at the window end
  std::int64_t contact_count = 0;     ///< particle–particle and particle–wall contacts with a force, at the window end
  std::int64_t particle_count = 0;    ///< particles in the system (discharged ones excluded), at the window end
  /// Full mode: powder level in the hopper as a fraction of its height, from the mass above the tube window at
  /// the loose bulk density (1 = full to the top), at the window end; 0 in periodic mode.
  double hopper_level = 0.0;
  /// Overlap δ/r of the contacts between spheres and of spheres with the screw and the tube, at the window end
  /// (r of the smaller sphere; geometric overlap of the centres, a JKR neck included): mean and largest.
  double mean_overlap_ratio = 0.0;
  double max_overlap_ratio = 0.0;
};

struct SteadyValue {
  double mean = 0.0;
  double ci_half_width = 0.0;
};

struct ConveyorResult {
  std::vector<FlowSample> samples;
  SteadyStateEstimate mass_flow;       ///< truncation point and CI of the mass flow; the others use the same start
  double mass_flow_kg_s = 0.0, mass_flow_ci_kg_s = 0.0;
  double steady_start_s = 0.0;
  SteadyValue fill_ratio, axial_velocity_m_s, backflow_kg_s, torque_nm, power_w;
  SteadyValue hopper_level;            ///< full mode: FlowSample::hopper_level over the steady samples
  double hopper_level_min = 0.0;       ///< full mode: its lowest steady sample (a starved hopper shows here)
  double load_torque_nm = 0.0;         ///< steady mean of the particles' torque on the screw about +axis (signed)
  std::vector<double> holdup_per_pitch_kg;   ///< at the end
  std::vector<double> fill_ratio_per_pitch;  ///< at the end
  double residence_time_mean_s = 0.0, residence_time_sd_s = 0.0;  ///< of the discharged particles
  std::int64_t residence_count = 0;
  MassLedger ledger;
  std::int64_t in_system_count = 0;
  double in_system_mass_kg = 0.0;
  double plug_flow_bound_kg_s = 0.0;   ///< ρ_b · π/4 (D² − d²) · pitch · n (full fill, no slip)
  double signed_speed_rpm = 0.0;
  int conveying_direction = 0;
  double time_step_s = 0.0;
  std::size_t steps = 0;
  double simulated_time_s = 0.0;
  double achieved_fill_level = 0.0;    ///< periodic: inserted bulk volume / free volume
  std::size_t particles_total = 0;     ///< particles in the engine at the end (in the system + discharged, not yet deleted)
  std::size_t prefill_count = 0;       ///< spheres placed by the pre-fill (0 without)
  double prefill_fill_ratio = 0.0;     ///< fill ratio of the conveying section right after the pre-fill
  double prefill_gap_ratio = 0.0;      ///< lattice gap of the pre-fill: nearest-neighbour distance / (2 r_max) − 1
  double revolution_period_s = 0.0;    ///< 60/|n|: the cycle of the full conveyor's steady-state batches
  double sample_interval_s = 0.0;      ///< window used: the card's (periodic) or revolution / round(revolution / card's)
  bool interrupted = false;            ///< stopped after ConveyorRunControl::stop_after_checkpoints (no analysis)
  std::size_t extensions = 0;          ///< times the run went past run.duration_s (run.min_steady_revolutions)
  double resumed_at_s = -1.0;          ///< time of the checkpoint the run continued from (-1: a fresh run)
  double mean_overlap_ratio = 0.0;     ///< mean over the steady samples of the sample's mean overlap δ/r
  double max_overlap_ratio = 0.0;      ///< largest overlap δ/r of any steady sample
};

/// Overlaps δ/r of touching spheres (r of the smaller one) and of spheres with the screw and with a two-sided tube shell of
/// radius `tube_radius_m` about the x axis (0: no tube), among the particles with active_by_id[id] != 0; x wraps
/// with period `period_x_m` > 0. With `shell` (the full conveyor's tube wall) the tube term is r − the distance to
/// that wall's surface, so its inlet window (no surface) and its rim count as the engine sees them; without it,
/// r − |ρ − R| for x in [tube_start_m, tube_end_m]. Returns {mean, max, contacts}; {0, 0, 0} without contacts.
struct OverlapStatistics {
  double mean_ratio = 0.0;
  double max_ratio = 0.0;
  std::size_t contacts = 0;
};
OverlapStatistics conveyor_overlaps(const ParticleArrays& particles, const std::vector<unsigned char>& active_by_id,
                                    const HelicoidScrew& screw, double tube_radius_m, double tube_start_m,
                                    double tube_end_m, double period_x_m, const ShellCylinderWall* shell = nullptr);

/// What the driver shows its observer at every output step.
struct ConveyorFrame {
  double time_s = 0.0;                         ///< simulation time (placement and settling included)
  double run_start_s = 0.0;                    ///< simulation time at which run.duration_s starts counting
  std::size_t index = 0;                       ///< output step counter
  const ParticleArrays* particles = nullptr;
  const std::vector<unsigned char>* active_by_id = nullptr;  ///< 1 = in the system
  const HelicoidScrew* screw = nullptr;        ///< at the frame's angle
  const FlowSample* last_sample = nullptr;     ///< may be null before the first window
};

struct ConveyorObserver {
  std::function<void(const ConveyorFrame&)> on_output;  ///< every output step
};

/// How a run is executed (not what is simulated): threads, checkpoints, resume.
struct ConveyorRunControl {
  int threads = 0;                         ///< OpenMP threads of this run (0: the default)
  /// Write a restart checkpoint every n-th output step (0: never) into checkpoint_dir: the engine's checkpoint
  /// engine.ckpt plus conveyor.state (screw time, window accumulators, sensors, ledger, factory RNG, in-system
  /// flags, samples so far; format version 2). The run then continues from the checkpoint it has just written (the engine
  /// rebuilds its neighbour list on reading), so a run resumed from any of its checkpoints repeats the rest of
  /// it bit for bit at a fixed thread count.
  std::size_t checkpoint_every = 0;
  std::string checkpoint_dir;
  std::string resume_dir;                  ///< continue from the checkpoint in this directory (same case)
  std::size_t stop_after_checkpoints = 0;  ///< tests: stop after writing this many checkpoints (0: never)
  /// Stages "fill" (periodic: spheres placed, settling between rounds) and "run" (simulated seconds of
  /// run.duration_s, the last window's mass flow and sphere count as detail); null: no reports.
  ProgressSink* progress = nullptr;
};

/// Validates the case (throws InputError naming the key and value).
void validate_conveyor_case(const ConveyorCase& c);
/// The screw of the case as the driver builds it (periodic: extended one lead beyond the domain on both sides).
HelicoidGeometry conveyor_screw_geometry(const ConveyorCase& c);
/// Signed screw speed [r/min] of the case.
double conveyor_signed_speed_rpm(const ConveyorCase& c);
/// Tube, end plate and hopper as triangles (part 0 tube, 1 end plate, 2 hopper), for VTK.
TriangleMesh conveyor_static_mesh(const ConveyorCase& c);
/// ρ_b · π/4 (D² − d²) · pitch · |n| [kg/s].
double plug_flow_bound_kg_s(const ConveyorCase& c);
/// Spheres the periodic fill aims at (the count run_conveyor places): fill_level · ρ_b · free volume of the
/// pitches / mean sphere mass, rounded.
std::size_t periodic_fill_sphere_count(const ConveyorCase& c);
/// Spheres of a full conveyor charged as the pre-fill charges it: the feed section's free volume between the
/// flights and the hopper column (width · feed length · height) at the loose lattice's solid fraction 0.56, the
/// conveying pitches at max(1, prefill.fill_level) · the bulk density. The run's own count moves around it.
std::size_t full_conveyor_sphere_capacity(const ConveyorCase& c);

/// Runs the case. Throws InputError (bad case), ModelError (mass balance), NumericalError (unstable step),
/// IoError (checkpoint files).
ConveyorResult run_conveyor(const ConveyorCase& c, const ConveyorObserver& observer = {},
                            const ConveyorRunControl& control = {});

}  // namespace auger::dem
