#pragma once
// The DEM engine: spheres, walls, per-material-pair contact models, neighbour list with persistent contact
// history, velocity-Verlet integration of translation and rotation.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "auger/dem/contact_model.hpp"
#include "auger/dem/neighbor_list.hpp"
#include "auger/dem/pair_batch.hpp"
#include "auger/dem/pair_history.hpp"
#include "auger/dem/particles.hpp"
#include "auger/dem/thread_governor.hpp"
#include "auger/dem/wall.hpp"

namespace auger::dem {

struct SimulationSettings {
  Box box;                                      ///< cell grid bounds; periodic axes wrap
  Vec3 gravity_m_s2{0.0, 0.0, -9.80665};
  double time_step_s = 0.0;                     ///< 0: automatic, rayleigh_fraction × the smallest Rayleigh time
  double rayleigh_fraction = 0.2;               ///< fraction of the Rayleigh time for the automatic step, (0, 0.5]
  double skin_m = 0.0;                          ///< Verlet skin; 0: 0.3 × the largest radius
  int sort_every_rebuilds = 20;                 ///< spatial sort (by cell) every n-th list rebuild; 0 = never
  ContactModelChoice model;                     ///< slot choices shared by all pairs
  /// Loops over fewer particles (or pairs) than this run on one thread (thread start-up costs more than it
  /// saves). Results do not depend on it: pair forces are gathered in a fixed order.
  std::size_t parallel_threshold = 2048;
  /// Delete particles whose centre left the box along a non-periodic axis (an outlet); checked at every list
  /// rebuild. Their mass and number are accumulated (removed_mass_kg, removed_count).
  bool remove_outside_box = false;
  /// Store every pair's force and torques of the last evaluation (72 bytes per touching pair and step), which
  /// remove_particles needs to take a removed particle's contributions out of its neighbours' forces. A run
  /// that removes no particle between steps may set false: the pass then stores only the pairs that cross a
  /// thread's block (which it needs itself), and remove_particles refuses with an InputError once forces exist.
  bool keep_pair_forces = true;
  /// Evaluate the particle–particle pairs through the batched kernels where they cover the model (pair_batch.hpp;
  /// every law except `mindlin_deresiewicz` and own-spin rolling). false: the scalar loop, which gives the same
  /// bits (the tests compare the two).
  bool batched_pairs = true;
  /// Steps choose between the whole OpenMP team and one thread by their measured wall time (ThreadGovernor,
  /// thread_governor.hpp): on a machine where other work holds a core the team can be slower than one thread.
  /// Results do not depend on it (any thread count gives the same bits). false: always the whole team.
  bool adaptive_threads = true;
};

/// Force and torque (about the origin) that the particles exert on one wall, summed over the last force
/// evaluation. Torque about an axis through p: (torque − p × force)·axis.
struct WallLoad {
  Vec3 force_n;
  Vec3 torque_about_origin_nm;
};

namespace detail {
/// The force pass's measured balance: scales the per-particle cost factors of each block [block_start[t],
/// block_start[t+1]) by its force-phase time over the blocks' mean, by at most ×1.25 or ×0.8 per call and kept
/// within [1/4, 4]. No change when there is one block, no time measured or the sizes do not match.
void correct_balance_factors(std::vector<double>& factor, const std::vector<std::size_t>& block_start,
                             const std::vector<double>& block_seconds);
}  // namespace detail

class Simulation {
 public:
  explicit Simulation(const SimulationSettings& settings);

  /// Adds a material; returns its index.
  int add_material(const Material& material);
  /// Sets the interaction coefficients of a material pair (symmetric).
  void set_interaction(int material_i, int material_j, const InteractionProperties& properties);
  /// Adds a wall (its material_id() must name a material); returns its index.
  std::size_t add_wall(std::unique_ptr<Wall> wall);
  /// Adds a sphere; returns its persistent id.
  std::uint32_t add_particle(const Vec3& position, const Vec3& velocity, double radius_m, int material,
                             const Vec3& angular_velocity = {});

  /// Builds pair models, chooses or checks the time step, builds the neighbour list and evaluates the initial
  /// forces. Called by step() when needed; call it again after adding particles, walls or materials.
  void initialize();
  /// Largest distance a sphere may move in one step, in its own radii: beyond it step() throws NumericalError
  /// naming the particle (an energy blow-up outruns the contact detection and would tunnel through walls).
  static constexpr double kMaxStepOverRadius = 0.5;

  /// One velocity-Verlet step. Throws NumericalError for a non-finite state or a sphere moving more than
  /// kMaxStepOverRadius of its radius in the step.
  void step();
  /// `steps` steps, the same as calling step() that many times (bit for bit), but each step's force pass also
  /// makes the next step's first half kick and drift while the particles are in cache.
  void run_steps(std::size_t steps);
  /// Steps until the time is within half a step of `time_s`.
  void run_until(double time_s);

  double time_s() const noexcept { return time_; }
  double time_step_s() const noexcept { return dt_; }
  /// Smallest Rayleigh time over the particles present  [s].
  double rayleigh_time_min_s() const;
  const ParticleArrays& particles() const noexcept { return particles_; }
  /// Mutable access (e.g. to set velocities); call initialize() after changing radii, masses or positions
  /// by more than the skin.
  ParticleArrays& particles() noexcept { return particles_; }
  const std::vector<WallLoad>& wall_loads() const noexcept { return wall_loads_; }
  std::size_t wall_count() const noexcept { return walls_.size(); }
  /// The wall added as `index` (e.g. to query a screw's angle); throws std::out_of_range for a bad index.
  const Wall& wall(std::size_t index) const { return *walls_.at(index); }
  const SimulationSettings& settings() const noexcept { return settings_; }
  std::size_t neighbor_rebuilds() const noexcept { return rebuilds_; }
  /// The thread-count choice of the steps so far (SimulationSettings::adaptive_threads).
  const ThreadGovernor& thread_governor() const noexcept { return thread_governor_; }
  /// Removes the particles with these persistent ids (duplicates allowed) together with their pair and wall
  /// contact histories. Survivors keep their ids (ids are never reused) and their contact histories; the
  /// survivors' current forces and torques lose the removed particles' contributions (so the next half kick
  /// does not feel them; wall_loads() keeps them until the next step); the neighbour list is rebuilt. An empty
  /// list returns at once. Throws InputError naming an id that is not present (nothing is removed then).
  /// Returns the number of particles removed; their mass and number add to removed_mass_kg / removed_count.
  std::size_t remove_particles(const std::vector<std::uint32_t>& ids);
  /// Removes every particle for which `remove(particles(), index)` is true; otherwise as above. Cost O(n)
  /// predicate calls when nothing is removed.
  template <class Predicate>
  std::size_t remove_particles_if(Predicate&& remove) {
    std::vector<std::size_t> kept;
    kept.reserve(particles_.size());
    for (std::size_t i = 0; i < particles_.size(); ++i) {
      if (!remove(static_cast<const ParticleArrays&>(particles_), i)) kept.push_back(i);
    }
    return keep_only(kept);
  }
  /// Mass and number of particles removed so far by `remove_outside_box` and `remove_particles`.
  double removed_mass_kg() const noexcept { return removed_mass_kg_; }
  std::size_t removed_count() const noexcept { return removed_count_; }
  /// Number of wall-contact evaluations that found all history slots of their particle taken (such a contact
  /// has no tangential/rolling memory for that step). Should stay 0; a growing count means a sphere touches
  /// more than 6 wall patches at once.
  std::size_t wall_slot_overflows() const noexcept { return wall_slot_overflows_; }
  std::size_t pair_count() const noexcept { return list_.pair_count(); }
  /// Number of particle–particle and particle–wall contacts with a force in the last evaluation.
  std::size_t active_contacts() const noexcept { return active_contacts_; }
  /// Number of particle–particle contacts with a force in the last evaluation (walls excluded).
  std::size_t active_pair_contacts() const noexcept { return active_pair_contacts_; }
  double kinetic_energy_j() const;
  /// History of the contact between two particles (by persistent id), or nullopt if the pair is not listed.
  std::optional<ContactHistory> pair_history(std::uint32_t id_a, std::uint32_t id_b) const;
  /// Changes gravity between steps (e.g. a slowly ramped load).
  void set_gravity(const Vec3& gravity_m_s2) noexcept { settings_.gravity_m_s2 = gravity_m_s2; }
  /// Forces a list rebuild and a spatial sort at the next step (tests, after teleporting particles).
  void request_rebuild(bool sort) noexcept { force_rebuild_ = true; force_sort_ = sort; }
  /// Reverses the storage order of the particles (tests: history must survive reordering).
  void reverse_storage_order();
  ParticleSnapshot snapshot() const { return make_snapshot(particles_, time_); }
  const PairModel& pair_model(int material_i, int material_j) const;

  /// Writes the dynamic state (time, step, particles with their forces, all contact histories) to a versioned
  /// binary file through a temporary file renamed into place. Materials, interactions, walls and settings are
  /// not stored: to restart, set up the same case without particles and call read_checkpoint. Throws IoError.
  void write_checkpoint(const std::string& path) const;
  /// Replaces the particles and histories by those of a checkpoint and continues from its time. Throws IoError
  /// for an unreadable, truncated, corrupted or foreign file and InputError when it does not fit this case
  /// (material index out of range).
  void read_checkpoint(const std::string& path);

 private:
  [[noreturn]] void throw_runaway_particle() const;
  void prepare();  // validation, pair models, time step, slot arrays (no list, no forces)
  void rebuild(bool sort, const std::vector<std::size_t>* explicit_order = nullptr);
  /// Keeps the particles at these indices (increasing), removes the others (see remove_particles).
  std::size_t keep_only(const std::vector<std::size_t>& kept);
  /// Force evaluation at the current positions: pair forces, gravity and walls into force_n/torque_nm. With
  /// `kick_half_step` the second half kick of velocity Verlet follows per block (fused). Returns false when a
  /// position or velocity is not finite after the kick (always true without the kick).
  /// With `drift_next` (and the kick) each block then also makes the next step's first half kick and drift, and
  /// the drift's findings wait in next_drift_* for that step (run_steps).
  bool compute_forces(double history_dt_s, bool kick_half_step, bool drift_next = false);
  /// One step; with `drift_next` its force pass begins the next one (see run_steps).
  void advance(bool drift_next);
  std::size_t pair_index(int a, int b) const { return static_cast<std::size_t>(a) * materials_.size() + b; }
  /// Partition of the particles into `blocks` contiguous index ranges for the force pass (see ForceBlocks).
  void build_force_blocks(std::size_t blocks);
  /// Which walls particle i must be searched against until the next list build (see wall_search_mask_).
  void build_wall_masks();
  /// Threads of the current step (step_threads_, or the whole team before the first step).
  int step_threads() const;

  SimulationSettings settings_;
  std::vector<Material> materials_;
  std::vector<InteractionProperties> interactions_;
  std::vector<unsigned char> interaction_set_;
  std::vector<PairModel> pair_models_;
  /// Per entry of pair_models_, the batch kernels' constants (refreshed by every force pass: they hold its dt).
  std::vector<detail::BatchConstants> batch_constants_;
  std::vector<std::unique_ptr<Wall>> walls_;
  std::vector<WallLoad> wall_loads_;
  ParticleArrays particles_;
  NeighborList list_;
  PairHistories pair_history_;   // parallel to the list's pairs; the cold part when a model needs it
  /// Result of one pair in the last force evaluation: force on the first particle (the second gets −force)
  /// and the torques on each. Valid where pair_active_ is 1 when settings_.keep_pair_forces (remove_particles
  /// needs them).
  struct PairOutput {
    Vec3 force_n, torque_first_nm, torque_second_nm;
  };
  template <bool Cohesive, bool Rolling>
  std::size_t force_pass(double history_dt_s, bool kick_half_step, bool drift_next, bool& finite);
  std::vector<PairOutput> pair_output_;       // parallel to the list's pairs
  std::vector<unsigned char> pair_active_;    // 1: the pair had a force in the last evaluation
  /// The threaded force pass without per-pair buffers and a gather: block b owns the particles
  /// [particle_start[b], particle_start[b+1]) and the pairs whose first particle it owns (the list is sorted
  /// by first). A pair whose second particle lies in a later block (a "cross" pair) is evaluated by both
  /// blocks, each with its own copy of the history (the list's for the first block, incoming_history for the
  /// second), and each adds its particle's share. Each block adds, per particle, gravity, the incoming cross
  /// pairs and its own and outgoing pairs in pair order, then walls: the summation order of every particle is
  /// the list order, the same for every block count (bit-identical results for any thread count). A barrier
  /// then separates the forces from the half kick, which moves what other blocks' cross pairs read.
  struct ForceBlocks {
    std::size_t blocks = 0;           ///< 0: not built
    std::size_t list_version = 0;     ///< list_version_ it was built for
    std::size_t particles = 0;
    std::vector<std::size_t> particle_start, pair_start, incoming_start, near_wall_start;
    /// Per block: [shared_start[b], shared_end[b]) spans the block's particles that other blocks' cross pairs
    /// read (empty when none). The half kick moves these last, after the rest of the block, and claims their
    /// cache lines for writing meanwhile (the other thread's reads left them shared). Only a speed hint: the
    /// barrier before the kick makes every order correct, and every order gives the same bits.
    std::vector<std::size_t> shared_start, shared_end;
    std::vector<std::uint32_t> incoming;  ///< per block, in pair order: cross pairs whose second it owns
    /// Per entry of `incoming`: the second block's copy of the pair's history and its flag (1: it had a force
    /// in the last evaluation), copied from the list's when the blocks are built.
    PairHistories incoming_history;
    std::vector<unsigned char> incoming_active;
  };
  ForceBlocks blocks_;
  /// Measured balance (threaded passes): the seconds each block spent on its forces since the blocks were built,
  /// and a per-particle factor on the estimated cost, corrected at every build by the blocks' measured times
  /// (the block boundaries change who evaluates what, never a result: any partition sums in list order).
  std::vector<double> block_seconds_;
  std::vector<double> balance_factor_;
  std::size_t list_version_ = 0;  // incremented by every list build
  /// list_version_ of the last non-cohesive force pass, which leaves every pair without a force with an empty
  /// history (Hertz resets it on separation); a JKR pass may not (a history from another law is kept until the
  /// pair first touches). While it equals list_version_, a pair inactive in the last pass needs no history check.
  std::size_t inactive_history_empty_version_ = static_cast<std::size_t>(-1);
  // Wall-contact history: fixed slots per particle, keyed by wall·2^16 + patch + 1 (0 = free).
  static constexpr int wall_slots = 6;
  std::vector<std::uint32_t> wall_slot_key_;
  std::vector<ContactHistory> wall_slot_history_;
  std::vector<std::pair<std::uint64_t, ContactHistory>> pending_histories_;  // from a checkpoint
  // The previous list and its histories during a rebuild that keeps every storage index (scratch kept between
  // rebuilds so that its memory is reused).
  std::vector<std::uint32_t> previous_first_, previous_second_, previous_start_;
  PairHistories previous_history_;
  std::vector<std::vector<WallContact>> thread_wall_buffers_;  // per-thread scratch of the force loop
  /// Wall loads per chunk of wall_load_chunk particles (chunk-major, then wall) of the last pass. The force
  /// blocks' bounds are multiples of the chunk, so one thread sums a chunk, in particle order, and the chunks
  /// are added in order: the wall loads do not depend on the thread count or on the measured block bounds.
  static constexpr std::size_t wall_load_chunk = 16;
  std::vector<WallLoad> chunk_wall_loads_;
  /// Near-wall mask, rebuilt with the list: walls with a bounded surface speed (masked_wall_, the first 32: fixed
  /// walls and the turning screw, Wall::surface_speed_bound_m_s) are searched for particle i only where bit w of
  /// wall_search_mask_[i] is set, i.e. where the wall lay within R + range + skin of the centre at the list build
  /// (a centre moves less than skin/2 before the next one, and a moving surface less than skin/2: advance()
  /// rebuilds when masked_wall_speed_m_s_ · (t − wall_mask_time_s_) reaches it). Other walls are searched for every
  /// particle. near_wall_particles_: the particles with any bit set.
  std::vector<unsigned char> masked_wall_;
  bool all_walls_masked_ = true;
  double masked_wall_speed_m_s_ = 0.0;  // largest surface speed bound of the masked walls
  std::vector<Vec3> wall_box_lo_, wall_box_hi_;  // Wall::bounding_box of each masked wall that has one
  std::vector<unsigned char> wall_boxed_;
  double wall_mask_time_s_ = 0.0;       // time of the walls' configuration the masks were built on
  std::vector<std::uint32_t> wall_search_mask_;
  std::vector<std::uint32_t> near_wall_particles_;
  std::vector<Vec3> wall_spin_;  // angular velocity of each wall, refreshed per force evaluation
  double particle_range_m_ = 0.0;  // largest |break-off overlap| of particle pairs
  double wall_range_m_ = 0.0;      // largest |break-off overlap| of particle–wall pairs
  std::size_t wall_slot_overflows_ = 0;
  double removed_mass_kg_ = 0.0;
  std::size_t removed_count_ = 0;
  double dt_ = 0.0;
  double time_ = 0.0;
  std::uint32_t next_id_ = 0;
  std::size_t rebuilds_ = 0;
  std::size_t active_contacts_ = 0;
  std::size_t active_pair_contacts_ = 0;
  bool initialized_ = false;
  bool force_rebuild_ = false;
  bool force_sort_ = false;
  /// The last force pass made the next step's first half kick and drift (run_steps); what the drift found:
  /// the largest squared displacement since the list build and whether a sphere ran away.
  bool next_drift_done_ = false;
  double next_drift_max_displacement2_ = 0.0;
  bool next_drift_runaway_ = false;
  ThreadGovernor thread_governor_;
  int step_threads_ = 0;  // threads of the current step (0: the whole team)
};

}  // namespace auger::dem
