// DEM engine: setup checks, neighbour list with persistent history, race-free OpenMP force loop, velocity Verlet.
#include "auger/dem/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <string>
#include <type_traits>
#include <utility>

#include "auger/core/error.hpp"
#include "auger/core/vector_growth.hpp"
#include "auger/dem/pair_batch.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

#if defined(__GNUC__)
#define AUGER_DEM_LAMBDA_INLINE __attribute__((always_inline))
#else
#define AUGER_DEM_LAMBDA_INLINE
#endif

namespace auger::dem {
namespace {

// The history helpers live beside ContactHistory (contact_model.hpp) so every field is covered in one place.
inline bool is_default(const ContactHistory& h) { return history_is_empty(h); }

inline ContactHistory flipped(const ContactHistory& h) { return reversed_orientation(h); }

// The cache-line size the kick's write claims step by (on another size the claims only cover less or more).
constexpr std::size_t kCacheLineBytes = 64;

// Asks for the cache line at `p` in a writable state ahead of a store. x86's PREFETCHW, written out because
// GCC emits __builtin_prefetch(p, 1) as a plain read prefetch (PREFETCHT0) unless built with -mprfchw; a
// read prefetch does not take a line that another core shares (measured: no gain, docs/benchmarks.md).
inline void prefetch_for_write(const void* p) {
#if defined(__x86_64__) && defined(__GNUC__)
  asm volatile("prefetchw %0" : : "m"(*static_cast<const char*>(p)));
#elif defined(__GNUC__)
  __builtin_prefetch(p, 1, 3);
#else
  (void)p;
#endif
}

std::uint64_t pair_key(std::uint32_t a, std::uint32_t b) {
  const std::uint64_t lo = std::min(a, b), hi = std::max(a, b);
  return (lo << 32) | hi;
}

}  // namespace

Simulation::Simulation(const SimulationSettings& settings) : settings_(settings) {
  if (!(settings_.rayleigh_fraction > 0.0 && settings_.rayleigh_fraction <= 0.5)) {
    throw InputError("DEM settings", "Rayleigh fraction " + format_value(settings_.rayleigh_fraction),
                     "give a fraction of the Rayleigh time in (0, 0.5]; 0.1 to 0.2 is usual");
  }
  if (settings_.time_step_s < 0.0 || settings_.skin_m < 0.0) {
    throw InputError("DEM settings", "negative time step " + format_value(settings_.time_step_s) +
                                         " s or skin " + format_value(settings_.skin_m) + " m",
                     "give 0 (automatic) or a positive value");
  }
}

int Simulation::add_material(const Material& material) {
  const std::size_t old = materials_.size();
  std::vector<InteractionProperties> interactions((old + 1) * (old + 1));
  std::vector<unsigned char> set((old + 1) * (old + 1), 0);
  for (std::size_t a = 0; a < old; ++a) {
    for (std::size_t b = 0; b < old; ++b) {
      interactions[a * (old + 1) + b] = interactions_[a * old + b];
      set[a * (old + 1) + b] = interaction_set_[a * old + b];
    }
  }
  interactions_.swap(interactions);
  interaction_set_.swap(set);
  materials_.push_back(material);
  initialized_ = false;
  return static_cast<int>(old);
}

void Simulation::set_interaction(int material_i, int material_j, const InteractionProperties& properties) {
  const int count = static_cast<int>(materials_.size());
  if (material_i < 0 || material_j < 0 || material_i >= count || material_j >= count) {
    throw InputError("DEM interactions", "material pair (" + std::to_string(material_i) + ", " +
                                             std::to_string(material_j) + ") does not exist",
                     "add both materials first (" + std::to_string(count) + " defined)");
  }
  interactions_[pair_index(material_i, material_j)] = properties;
  interactions_[pair_index(material_j, material_i)] = properties;
  interaction_set_[pair_index(material_i, material_j)] = 1;
  interaction_set_[pair_index(material_j, material_i)] = 1;
  initialized_ = false;
}

std::size_t Simulation::add_wall(std::unique_ptr<Wall> wall) {
  if (!wall) throw InputError("DEM walls", "null wall", "pass a constructed wall");
  walls_.push_back(std::move(wall));
  initialized_ = false;
  return walls_.size() - 1;
}

std::uint32_t Simulation::add_particle(const Vec3& position, const Vec3& velocity, double radius_m, int material,
                                       const Vec3& angular_velocity) {
  if (material < 0 || material >= static_cast<int>(materials_.size())) {
    throw InputError("DEM particles", "material index " + std::to_string(material) + " does not exist",
                     "add the material before the particles");
  }
  if (!(radius_m > 0.0) || !std::isfinite(radius_m)) {
    throw InputError("DEM particles", "particle radius " + format_value(radius_m) + " m",
                     "give a finite radius > 0");
  }
  const Material& m = materials_[material];
  if (!(m.density_kg_m3 > 0.0)) {
    throw InputError("DEM particles", "material '" + m.name + "' has density " + format_value(m.density_kg_m3),
                     "give particle materials a density > 0 kg/m^3");
  }
  const std::uint32_t id = next_id_++;
  particles_.push_back(position, velocity, angular_velocity, radius_m, m.density_kg_m3, material, id);
  initialized_ = false;
  return id;
}

double Simulation::rayleigh_time_min_s() const {
  double t = infinite;
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    const Material& m = materials_[particles_.material[i]];
    t = std::min(t, rayleigh_time(particles_.radius_m[i], m.density_kg_m3, m.youngs_modulus_pa, m.poisson_ratio));
  }
  return t;
}

const PairModel& Simulation::pair_model(int material_i, int material_j) const {
  return pair_models_.at(pair_index(material_i, material_j));
}

void Simulation::initialize() {
  prepare();
  rebuild(true);
  compute_forces(0.0, false);  // forces at the current instant: the springs hold their state at this time
}

void Simulation::prepare() {
  const std::size_t n = particles_.size();
  const std::size_t nm = materials_.size();
  for (const auto& w : walls_) {
    if (w->material_id() < 0 || w->material_id() >= static_cast<int>(nm)) {
      throw InputError("DEM walls", "wall '" + w->describe() + "' uses material " +
                                        std::to_string(w->material_id()) + ", which does not exist",
                       "add the wall material and set the wall's material id");
    }
  }
  std::vector<unsigned char> particle_material(nm, 0), wall_material(nm, 0);
  for (int m : particles_.material) particle_material[m] = 1;
  for (const auto& w : walls_) wall_material[w->material_id()] = 1;
  double r_max = 0.0, r_min = infinite, m_min = infinite;
  for (std::size_t i = 0; i < n; ++i) {
    r_max = std::max(r_max, particles_.radius_m[i]);
    r_min = std::min(r_min, particles_.radius_m[i]);
    m_min = std::min(m_min, particles_.mass_kg[i]);
  }
  pair_models_.assign(nm * nm, PairModel{});
  particle_range_m_ = 0.0;
  wall_range_m_ = 0.0;
  double omega_max = 0.0;  // stiffest linearised contact, for the stability check of a fixed step
  for (std::size_t a = 0; a < nm; ++a) {
    for (std::size_t b = 0; b < nm; ++b) {
      const bool particle_pair = particle_material[a] && particle_material[b];
      const bool wall_pair = particle_material[a] && wall_material[b];
      if (!particle_pair && !wall_pair && !(particle_material[b] && wall_material[a])) continue;
      const std::string where = "interaction " + materials_[a].name + "-" + materials_[b].name;
      if (!interaction_set_[pair_index(static_cast<int>(a), static_cast<int>(b))]) {
        throw InputError(where, "no interaction coefficients for a material pair that can touch",
                         "set restitution, friction, rolling friction and surface energy for this pair");
      }
      const PairModel model = build_pair_model(settings_.model, materials_[a], materials_[b],
                                               interactions_[pair_index(static_cast<int>(a), static_cast<int>(b))],
                                               where);
      pair_models_[pair_index(static_cast<int>(a), static_cast<int>(b))] = model;
      if (n == 0) continue;
      // Reference state: overlap of 1 % of the smallest radius, or the JKR zero-load contact if larger.
      auto omega = [&](double r_eff, double m_eff) {
        double a_ref = std::sqrt(r_eff * 0.01 * r_min);
        if (model.cohesive()) a_ref = std::max(a_ref, jkr_zero_load_radius(r_eff, model.e_eff_pa, model.gamma_j_m2));
        return std::sqrt(normal_stiffness_from_radius(a_ref, model.e_eff_pa) / m_eff);
      };
      if (particle_pair) {
        particle_range_m_ = std::max(particle_range_m_, -model.break_off_overlap(0.5 * r_max));
        omega_max = std::max(omega_max, omega(0.5 * r_min, 0.5 * m_min));
      }
      if (wall_pair) {
        wall_range_m_ = std::max(wall_range_m_, -model.break_off_overlap(r_max));
        omega_max = std::max(omega_max, omega(r_min, m_min));
      }
    }
  }
  const double t_rayleigh = rayleigh_time_min_s();
  if (settings_.time_step_s == 0.0) {
    dt_ = n > 0 ? settings_.rayleigh_fraction * t_rayleigh : 0.0;
  } else {
    dt_ = settings_.time_step_s;
    const double oscillator_limit = omega_max > 0.0 ? 2.0 / omega_max : infinite;
    if (n > 0 && (dt_ > t_rayleigh || dt_ > oscillator_limit)) {
      throw InputError("DEM settings: time step",
                       "fixed time step " + format_value(dt_) + " s is unstable: the smallest Rayleigh time is " +
                           format_value(t_rayleigh) + " s and the stiffest contact (overlap 1 % of the smallest "
                           "radius) allows at most 2/omega = " + format_value(oscillator_limit) + " s",
                       "use the automatic step (0) or at most " +
                           format_value(0.2 * std::min(t_rayleigh, oscillator_limit)) + " s");
    }
  }
  if (settings_.skin_m == 0.0) settings_.skin_m = 0.3 * r_max;
  // Walls with a bounded surface speed (fixed ones, the turning screw: Wall::surface_speed_bound_m_s) are searched
  // only near the particles that were within reach at the last list build (wall_search_mask_; the first 32 walls);
  // every other wall for all particles. Their bounding boxes never change: taken once, here.
  masked_wall_.assign(walls_.size(), 0);
  wall_box_lo_.assign(walls_.size(), Vec3{});
  wall_box_hi_.assign(walls_.size(), Vec3{});
  wall_boxed_.assign(walls_.size(), 0);
  all_walls_masked_ = true;
  masked_wall_speed_m_s_ = 0.0;
  for (std::size_t wi = 0; wi < walls_.size(); ++wi) {
    const double speed = walls_[wi]->surface_speed_bound_m_s();
    masked_wall_[wi] = (wi < 32 && std::isfinite(speed)) ? 1 : 0;
    all_walls_masked_ = all_walls_masked_ && masked_wall_[wi] != 0;
    if (!masked_wall_[wi]) continue;
    masked_wall_speed_m_s_ = std::max(masked_wall_speed_m_s_, speed);
    wall_boxed_[wi] = walls_[wi]->bounding_box(wall_box_lo_[wi], wall_box_hi_[wi]) ? 1 : 0;
  }
  wall_slot_key_.resize(n * wall_slots, 0);
  wall_slot_history_.resize(n * wall_slots);
  wall_loads_.assign(walls_.size(), WallLoad{});
  initialized_ = true;
}

void Simulation::rebuild(bool sort, const std::vector<std::size_t>* explicit_order) {
  for (auto& p : particles_.position_m) p = settings_.box.wrap(p);
  // The list build and the history carry-over run on this step's threads (all of the team, or one: see
  // step_threads_); an unreachable threshold keeps them serial.
  const bool parallel = particles_.size() >= settings_.parallel_threshold && step_threads() > 1;
  const std::size_t list_threshold = parallel ? settings_.parallel_threshold : static_cast<std::size_t>(-1);
  std::vector<std::size_t> kept;
  bool compact = false;
  if (settings_.remove_outside_box && explicit_order == nullptr) {
    const Box& box = settings_.box;
    for (std::size_t i = 0; i < particles_.size(); ++i) {
      bool inside = true;
      for (int axis = 0; axis < 3; ++axis) {
        const double x = particles_.position_m[i][axis];
        if (!box.periodic[axis] && (x < box.lo[axis] || x > box.hi[axis])) inside = false;
      }
      if (inside) {
        kept.push_back(i);
      } else {
        removed_mass_kg_ += particles_.mass_kg[i];
        ++removed_count_;
      }
    }
    compact = kept.size() < particles_.size();
  }
  const bool permute = sort || explicit_order != nullptr || compact;
  const bool have_previous = pair_history_.size() == list_.pair_count() && list_.pair_count() > 0;
  // Carry the contact histories over to the new list. When every particle keeps its storage index (no sort,
  // no reorder, no removal, no histories pending from a checkpoint: most rebuilds), a pair (i, j), i < j, of the
  // new list is looked up among the previous pairs of i; otherwise by the pair of persistent ids, the histories
  // saved oriented as seen from the lower id, sorted by key.
  const bool by_index = !permute && pending_histories_.empty();
  std::vector<std::pair<std::uint64_t, ContactHistory>> saved;
  if (by_index) {
    if (have_previous) {
      previous_first_ = list_.first();
      previous_second_ = list_.second();
      previous_history_.swap(pair_history_);
    } else {
      previous_first_.clear();
      previous_second_.clear();
      previous_history_.clear();
    }
  } else {
    saved.swap(pending_histories_);  // histories read from a checkpoint, if any
    for (std::size_t k = 0; have_previous && k < pair_history_.size(); ++k) {
      if (pair_history_.empty_at(k)) continue;
      const ContactHistory h = pair_history_.get(k);
      const std::uint32_t a = particles_.id[list_.first()[k]], b = particles_.id[list_.second()[k]];
      saved.emplace_back(pair_key(a, b), a < b ? h : flipped(h));
    }
    std::sort(saved.begin(), saved.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  }
  if (permute) {
    std::vector<std::size_t> order;
    if (explicit_order != nullptr) {
      order = *explicit_order;
    } else if (compact) {
      order = kept;  // compaction (sorting resumes at the next sorting rebuild)
    } else {
      list_.build(particles_.position_m, particles_.radius_m, settings_.box, particle_range_m_, settings_.skin_m,
                list_threshold);
      order = list_.cell_order();
    }
    particles_.permute(order);
    std::vector<std::uint32_t> keys(order.size() * wall_slots);
    std::vector<ContactHistory> histories(order.size() * wall_slots);
    for (std::size_t k = 0; k < order.size(); ++k) {
      for (int s = 0; s < wall_slots; ++s) {
        keys[k * wall_slots + s] = wall_slot_key_[order[k] * wall_slots + s];
        histories[k * wall_slots + s] = wall_slot_history_[order[k] * wall_slots + s];
      }
    }
    wall_slot_key_.swap(keys);
    wall_slot_history_.swap(histories);
  }
  list_.build(particles_.position_m, particles_.radius_m, settings_.box, particle_range_m_, settings_.skin_m,
                list_threshold);
  const std::size_t pairs = list_.pair_count();
  // Every entry is written below (carried over or default), in parallel: no serial clearing pass first.
  pair_history_.set_cold(needs_cold_history(settings_.model));
  pair_history_.resize(pairs);
  const std::uint32_t* first = list_.first().data();
  const std::uint32_t* second = list_.second().data();
  PairHistories& history = pair_history_;
  const auto loop_count = static_cast<std::ptrdiff_t>(pairs);
  if (by_index && !previous_first_.empty()) {
    // CSR index of the previous list by first particle (it was sorted by first).
    const std::size_t n = particles_.size();
    previous_start_.assign(n + 1, 0);
    for (std::uint32_t i : previous_first_) ++previous_start_[i + 1];
    for (std::size_t i = 0; i < n; ++i) previous_start_[i + 1] += previous_start_[i];
    const std::uint32_t* start = previous_start_.data();
    const std::uint32_t* old_second = previous_second_.data();
    const PairHistories& old_history = previous_history_;
#pragma omp parallel for schedule(static) if (parallel)
    for (std::ptrdiff_t kk = 0; kk < loop_count; ++kk) {
      const auto k = static_cast<std::size_t>(kk);
      const std::uint32_t i = first[k], j = second[k];
      bool carried = false;
      for (std::uint32_t q = start[i]; q < start[i + 1]; ++q) {
        if (old_second[q] == j) {
          history.copy(k, old_history, q);
          carried = true;
          break;
        }
      }
      if (!carried) history.reset(k);
    }
  } else if (saved.empty()) {
    pair_history_.reset_all();
  } else {
    const std::uint32_t* id = particles_.id.data();
#pragma omp parallel for schedule(static) if (parallel)
    for (std::ptrdiff_t kk = 0; kk < loop_count; ++kk) {
      const auto k = static_cast<std::size_t>(kk);
      const std::uint32_t a = id[first[k]], b = id[second[k]];
      const std::uint64_t key = pair_key(a, b);
      auto it = std::lower_bound(saved.begin(), saved.end(), key,
                                 [](const auto& x, std::uint64_t v) { return x.first < v; });
      if (it != saved.end() && it->first == key) {
        history.set(k, a < b ? it->second : flipped(it->second));
      } else {
        history.reset(k);
      }
    }
  }
  resize_with_headroom(pair_output_, pairs);  // valid where pair_active_ says so
  resize_with_headroom(pair_active_, pairs);
  std::fill(pair_active_.begin(), pair_active_.end(), static_cast<unsigned char>(0));
  ++list_version_;
  build_wall_masks();
  ++rebuilds_;
}

std::size_t Simulation::remove_particles(const std::vector<std::uint32_t>& ids) {
  if (ids.empty()) return 0;
  std::vector<std::uint32_t> wanted(ids);
  std::sort(wanted.begin(), wanted.end());
  wanted.erase(std::unique(wanted.begin(), wanted.end()), wanted.end());
  std::vector<unsigned char> found(wanted.size(), 0);
  std::vector<std::size_t> kept;
  kept.reserve(particles_.size());
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    const auto it = std::lower_bound(wanted.begin(), wanted.end(), particles_.id[i]);
    if (it != wanted.end() && *it == particles_.id[i]) {
      found[static_cast<std::size_t>(it - wanted.begin())] = 1;
    } else {
      kept.push_back(i);
    }
  }
  for (std::size_t k = 0; k < wanted.size(); ++k) {
    if (!found[k]) {
      throw InputError("DEM remove_particles", "particle id " + std::to_string(wanted[k]) +
                                                   " is not in the simulation (" +
                                                   std::to_string(particles_.size()) + " particles, ids below " +
                                                   std::to_string(next_id_) + ")",
                       "pass ids returned by add_particle of particles still present (particles().id)");
    }
  }
  return keep_only(kept);
}

std::size_t Simulation::keep_only(const std::vector<std::size_t>& kept) {
  const std::size_t n = particles_.size();
  if (kept.size() == n) return 0;
  if (initialized_ && rebuilds_ > 0 && !settings_.keep_pair_forces) {
    throw InputError("DEM remove_particles",
                     "this simulation does not keep the pair forces of the last evaluation "
                     "(SimulationSettings::keep_pair_forces = false), which removing particles between steps needs "
                     "to correct the neighbours' forces; nothing was removed",
                     "set SimulationSettings::keep_pair_forces = true when the simulation is created");
  }
  std::vector<unsigned char> removed(n, 1);
  for (std::size_t i : kept) removed[i] = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!removed[i]) continue;
    removed_mass_kg_ += particles_.mass_kg[i];
    ++removed_count_;
  }
  if (rebuilds_ == 0) {  // no list or histories yet: initialize() builds them
    particles_.permute(kept);
    return n - kept.size();
  }
  if (initialized_ && pair_output_.size() == list_.pair_count() && pair_active_.size() == list_.pair_count()) {
    // Take the removed particles' pair contributions of the last force evaluation out of the survivors' force
    // and torque (the gather added +force/torque_first to the first particle, −force/torque_second to the
    // second).
    const auto& first = list_.first();
    const auto& second = list_.second();
    for (std::size_t k = 0; k < pair_output_.size(); ++k) {
      const std::size_t i = first[k], j = second[k];
      if (removed[i] == removed[j] || !pair_active_[k]) continue;
      const PairOutput& out = pair_output_[k];
      if (removed[j]) {
        particles_.force_n[i] -= out.force_n;
        particles_.torque_nm[i] -= out.torque_first_nm;
      } else {
        particles_.force_n[j] += out.force_n;
        particles_.torque_nm[j] -= out.torque_second_nm;
      }
    }
  }
  // Particles added since the last prepare() have no wall slots yet (prepare() would append empty ones).
  wall_slot_key_.resize(n * wall_slots, 0);
  wall_slot_history_.resize(n * wall_slots);
  // Rebuild in the kept order: histories are re-attached by id pair (those of removed particles are dropped),
  // wall slots follow their particle, the list is valid again.
  rebuild(false, &kept);
  return n - kept.size();
}

void Simulation::reverse_storage_order() {
  if (!initialized_) initialize();
  const std::size_t n = particles_.size();
  std::vector<std::size_t> order(n);
  for (std::size_t k = 0; k < n; ++k) order[k] = n - 1 - k;
  rebuild(false, &order);
}

std::optional<ContactHistory> Simulation::pair_history(std::uint32_t id_a, std::uint32_t id_b) const {
  for (std::size_t k = 0; k < list_.pair_count() && k < pair_history_.size(); ++k) {
    const std::uint32_t a = particles_.id[list_.first()[k]], b = particles_.id[list_.second()[k]];
    if ((a == id_a && b == id_b) || (a == id_b && b == id_a)) return pair_history_.get(k);
  }
  return std::nullopt;
}

void Simulation::build_wall_masks() {
  const std::size_t n = particles_.size();
  const std::size_t wall_count = walls_.size();
  wall_search_mask_.assign(n, 0U);
  near_wall_particles_.clear();
  if (wall_count == 0) return;
  const double reach = wall_range_m_ + list_.skin();
  // The masks hold for the walls where they are now (a moving wall is then rebuilt on before it moves skin/2).
  for (auto& wall : walls_) wall->set_time(time_);
  wall_mask_time_s_ = time_;
  // A masked wall with a bounding box is not queried for a sphere farther than its reach from the box.
  const std::size_t masked = std::min<std::size_t>(wall_count, 32);
  const bool parallel = n >= settings_.parallel_threshold && step_threads() > 1;
  const auto loop_count = static_cast<std::ptrdiff_t>(n);
#pragma omp parallel num_threads(step_threads()) if (parallel)
  {
    std::vector<WallContact> buffer;
#pragma omp for schedule(static)
    for (std::ptrdiff_t ii = 0; ii < loop_count; ++ii) {
      const auto i = static_cast<std::size_t>(ii);
      const Vec3& x = particles_.position_m[i];
      const double margin = particles_.radius_m[i] + reach;
      std::uint32_t mask = 0;
      for (std::size_t wi = 0; wi < masked; ++wi) {
        if (!masked_wall_[wi]) continue;
        if (wall_boxed_[wi]) {
          const Vec3 &lo = wall_box_lo_[wi], &hi = wall_box_hi_[wi];
          if (x.x < lo.x - margin || x.x > hi.x + margin || x.y < lo.y - margin || x.y > hi.y + margin ||
              x.z < lo.z - margin || x.z > hi.z + margin)
            continue;
        }
        buffer.clear();
        walls_[wi]->find_contacts(x, particles_.radius_m[i], reach, buffer);
        if (!buffer.empty()) mask |= 1U << wi;
      }
      wall_search_mask_[i] = mask;
      // A slot of a masked wall that will not be searched would be found unseen (and freed) by the next
      // evaluation anyway: free it now, so that a particle that is not searched at all holds no slot.
      std::uint32_t* keys = &wall_slot_key_[i * wall_slots];
      for (int s = 0; s < wall_slots; ++s) {
        if (keys[s] == 0U) continue;
        const std::size_t wi = keys[s] >> 16;
        if (wi < masked && masked_wall_[wi] && !(mask & (1U << wi))) {
          keys[s] = 0U;
          wall_slot_history_[i * wall_slots + s] = ContactHistory{};
        }
      }
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (wall_search_mask_[i] != 0U) near_wall_particles_.push_back(static_cast<std::uint32_t>(i));
  }
}

void detail::correct_balance_factors(std::vector<double>& factor, const std::vector<std::size_t>& block_start,
                                     const std::vector<double>& block_seconds) {
  const std::size_t blocks = block_seconds.size();
  if (blocks < 2 || block_start.size() != blocks + 1 || block_start[blocks] > factor.size()) return;
  double total = 0.0;
  for (const double t : block_seconds) total += t;
  if (!(total > 0.0)) return;
  const double mean = total / static_cast<double>(blocks);
  for (std::size_t t = 0; t < blocks; ++t) {
    // By at most 25 % a build (timing noise must not swing the boundaries), between 1/4 and 4 overall.
    const double correction = std::clamp(block_seconds[t] / mean, 0.8, 1.25);
    for (std::size_t i = block_start[t]; i < block_start[t + 1]; ++i) {
      factor[i] = std::clamp(factor[i] * correction, 0.25, 4.0);
    }
  }
}

void Simulation::build_force_blocks(std::size_t blocks) {
  const std::size_t n = particles_.size();
  const std::size_t pairs = list_.pair_count();
  const std::uint32_t* first = list_.first().data();
  const std::uint32_t* second = list_.second().data();
  ForceBlocks& b = blocks_;
  const std::size_t old_blocks = b.blocks, old_particles = b.particles;
  b.blocks = blocks;
  b.list_version = list_version_;
  b.particles = n;
  // Balance an estimated cost: a listed pair costs 1 (distance test), one that carries a history (it touched
  // at the last evaluation: it will most likely be evaluated in full) 4, a particle 1 (gravity, kick), a
  // near-wall particle 2 more. A cross pair (the other particle in a later block) is evaluated by both blocks:
  // it counts for both particles. Two passes: the cross pairs are those of the first split. (Counting every
  // listed pair alike, in the settled 100k bed one block had 11 % more touching pairs of its own, and its
  // thread 7 % more time in the force pass.)
  const bool weigh_by_history = pair_history_.size() == pairs;
  // The estimate misses what the measurement sees (the batch kernels change the relative costs; walls, denser
  // layers): each particle's cost is scaled by a factor that the blocks' measured force-phase times correct at every
  // build (correct_balance_factors).
  const bool measured = old_particles == n && old_blocks == blocks && blocks > 1 && balance_factor_.size() == n &&
                        block_seconds_.size() == blocks && b.particle_start.size() == blocks + 1;
  if (measured) {
    detail::correct_balance_factors(balance_factor_, b.particle_start, block_seconds_);  // the old blocks
  } else {
    balance_factor_.assign(n, 1.0);
  }
  block_seconds_.assign(blocks, 0.0);
  std::vector<double> cost(n + 1, 0.0), incoming_cost(n, 0.0);
  b.particle_start.assign(blocks + 1, n);
  b.particle_start[0] = 0;
  for (int pass = 0; pass < (blocks > 1 ? 2 : 1); ++pass) {
    std::size_t k = 0, near = 0, block = 0;
    std::fill(incoming_cost.begin(), incoming_cost.end(), 0.0);
    for (std::size_t i = 0; i < n; ++i) {
      while (block + 1 < blocks && i >= b.particle_start[block + 1]) ++block;
      const std::size_t block_end = pass == 0 ? n : b.particle_start[block + 1];
      double c = 1.0 + incoming_cost[i];
      for (; k < pairs && first[k] == i; ++k) {
        const double pair_cost = weigh_by_history && !pair_history_.empty_at(k) ? 4.0 : 1.0;
        c += pair_cost;
        if (second[k] >= block_end) incoming_cost[second[k]] += pair_cost;  // cross pair (second pass)
      }
      if (near < near_wall_particles_.size() && near_wall_particles_[near] == i) { c += 2.0; ++near; }
      cost[i + 1] = cost[i] + c * balance_factor_[i];
    }
    std::vector<std::size_t> start(blocks + 1, n);
    start[0] = 0;
    for (std::size_t t = 1; t < blocks; ++t) {
      const double target = cost[n] * static_cast<double>(t) / static_cast<double>(blocks);
      const auto it = std::lower_bound(cost.begin(), cost.end(), target);
      // On a multiple of the wall-load chunk: every chunk is summed by one block (see wall_load_chunk).
      const std::size_t at = static_cast<std::size_t>(it - cost.begin());
      const std::size_t rounded = (at + wall_load_chunk / 2) / wall_load_chunk * wall_load_chunk;
      start[t] = std::max(start[t - 1], std::min(n, rounded));
    }
    b.particle_start.swap(start);
  }
  b.pair_start.assign(blocks + 1, pairs);
  b.near_wall_start.assign(blocks + 1, near_wall_particles_.size());
  for (std::size_t t = 0; t < blocks; ++t) {
    const std::size_t start = b.particle_start[t];
    b.pair_start[t] = static_cast<std::size_t>(
        std::lower_bound(first, first + pairs, static_cast<std::uint32_t>(start)) - first);
    b.near_wall_start[t] = static_cast<std::size_t>(
        std::lower_bound(near_wall_particles_.begin(), near_wall_particles_.end(), static_cast<std::uint32_t>(start)) -
        near_wall_particles_.begin());
  }
  // Block of a particle index (blocks are few: a linear scan of the boundaries per cross pair is cheap).
  auto block_of = [&](std::size_t i) {
    std::size_t t = 0;
    while (t + 1 < blocks && i >= b.particle_start[t + 1]) ++t;
    return t;
  };
  std::vector<std::vector<std::uint32_t>> incoming(blocks);
  for (std::size_t t = 0; t < blocks; ++t) {
    const std::size_t end = b.particle_start[t + 1];
    for (std::size_t k = b.pair_start[t]; k < b.pair_start[t + 1]; ++k) {
      if (second[k] >= end) incoming[block_of(second[k])].push_back(static_cast<std::uint32_t>(k));
    }
  }
  b.incoming.clear();
  b.incoming_start.assign(blocks + 1, 0);
  for (std::size_t t = 0; t < blocks; ++t) {
    b.incoming_start[t] = b.incoming.size();
    b.incoming.insert(b.incoming.end(), incoming[t].begin(), incoming[t].end());  // pair order within a block
  }
  b.incoming_start[blocks] = b.incoming.size();
  // The span of each block's particles that other blocks read: the first particles of the incoming pairs (read
  // by the second's block) and the second particles (read by the first's).
  b.shared_start.assign(blocks, 0);
  b.shared_end.assign(blocks, 0);
  // Each span starts inverted ([end, start): empty once clamped) and widens to cover its particles.
  for (std::size_t t = 0; t < blocks; ++t) {
    b.shared_start[t] = b.particle_start[t + 1];
    b.shared_end[t] = b.particle_start[t];
  }
  auto widen = [&](std::size_t i) {
    const std::size_t t = block_of(i);
    b.shared_start[t] = std::min(b.shared_start[t], i);
    b.shared_end[t] = std::max(b.shared_end[t], i + 1);
  };
  for (const std::uint32_t k : b.incoming) {
    widen(first[k]);
    widen(second[k]);
  }
  for (std::size_t t = 0; t < blocks; ++t) {
    if (b.shared_start[t] >= b.shared_end[t]) b.shared_start[t] = b.shared_end[t] = b.particle_start[t];
  }
  // The incoming cross pairs' own copies of their histories, from the list's (the two are then updated alike).
  const bool have_histories = pair_history_.size() == pairs && pair_active_.size() == pairs;
  b.incoming_history.set_cold(pair_history_.has_cold());
  b.incoming_history.resize(b.incoming.size());
  b.incoming_active.assign(b.incoming.size(), 0);
  for (std::size_t c = 0; c < b.incoming.size(); ++c) {
    if (have_histories) {
      b.incoming_history.copy(c, pair_history_, b.incoming[c]);
      b.incoming_active[c] = pair_active_[b.incoming[c]];
    } else {
      b.incoming_history.reset(c);
    }
  }
}

template <bool Cohesive, bool Rolling>
std::size_t Simulation::force_pass(double history_dt_s, bool kick_half_step, bool drift_next, bool& all_finite) {
  // Instantiated per normal law (cohesive or not) and rolling (any or none), chosen once per evaluation: the
  // slot choice is shared by all pairs, so nothing in the loop switches on it.
  const std::size_t n = particles_.size();
  const std::uint32_t* first = list_.first().data();
  const std::uint32_t* second = list_.second().data();
  const Vec3* x = particles_.position_m.data();
  Vec3* v = particles_.velocity_m_s.data();
  Vec3* w = particles_.angular_velocity_rad_s.data();
  Vec3* force = particles_.force_n.data();
  Vec3* torque = particles_.torque_nm.data();
  const double* radius = particles_.radius_m.data();
  const double* mass = particles_.mass_kg.data();
  const double* inertia = particles_.inertia_kg_m2.data();
  const int* material = particles_.material.data();
  // Captured by pointer: the lambdas below capture by value.
  PairHistories* const histories = &pair_history_;
  PairOutput* output = pair_output_.data();
  unsigned char* active_of = pair_active_.data();
  // The incoming cross pairs' copies of their histories (see ForceBlocks::incoming_history).
  const std::uint32_t* incoming = blocks_.incoming.data();
  PairHistories* const incoming_histories = &blocks_.incoming_history;
  unsigned char* const incoming_active = blocks_.incoming_active.data();
  // A history array and its flags, for the batch kernels' gather and scatter.
  struct HistoryStore {
    PairHistories* histories;
    Vec3* springs;
    PairContactState* states;
    PairHistoryCold* colds;  // null without the cold part
    unsigned char* active;
  };
  const HistoryStore own_store{histories, histories->springs(), histories->states(), histories->colds(), active_of};
  const HistoryStore incoming_store{incoming_histories, incoming_histories->springs(), incoming_histories->states(),
                                    incoming_histories->colds(), incoming_active};
  const PairModel* models = pair_models_.data();
  const std::size_t material_count = materials_.size();
  const bool single_model = material_count == 1;
  const bool need_rolling_inertia = Rolling && settings_.model.rolling == RollingLaw::epsd;
  // Pairs' results are stored only for remove_particles.
  const bool keep_outputs = settings_.keep_pair_forces;
  // Every pair model covered by the batch kernels (pair_batch.hpp: Hertz– or JKR–Mindlin, rolling none,
  // constant torque or EPSD): a block's pairs go through them, each lane with its pair's model.
  const std::size_t model_count = pair_models_.size();
  batch_constants_.resize(model_count);
  bool batched = settings_.batched_pairs && model_count > 0;
  for (std::size_t q = 0; q < model_count; ++q) {
    batch_constants_[q] = detail::batch_constants(models[q], history_dt_s);
    batch_constants_[q].cohesive_kinematics = Cohesive;
    batched = batched && batch_constants_[q].law != detail::BatchLaw::none;
  }
  const detail::BatchConstants* batch_constants = batch_constants_.data();
  const bool epsd_batch = Rolling && settings_.model.rolling == RollingLaw::epsd;
  // Pairs inactive in the last pass have empty histories (see inactive_history_empty_version_): the pairs out of
  // reach need no history check unless they had a force.
  const bool inactive_histories_empty = inactive_history_empty_version_ == list_version_;
  const double dt = history_dt_s;  // spring increments v·dt (0 when re-evaluating the same instant)
  const double half = 0.5 * dt_;
  // The next step's drift (drift_next): the same operations as step()'s drift loop, per block.
  Vec3* const drifted_x = particles_.position_m.data();
  const double drift_dt = dt_;
  const Vec3* reference = list_.reference_positions().data();
  const bool have_reference = list_.reference_positions().size() == n;
  const double runaway_factor2 = kMaxStepOverRadius * kMaxStepOverRadius / (drift_dt * drift_dt);
  double drift_max_displacement2 = 0.0;
  bool drift_runaway = false;
  const double range = particle_range_m_;
  const Vec3 g = settings_.gravity_m_s2;
  // Minimum image by one conditional shift per periodic axis: between rebuilds positions are unwrapped by at
  // most skin/2 and listed pairs are closer than the cutoff (< L/2), so |d| < L and one shift suffices.
  bool periodic[3];
  double length[3], half_length[3];
  for (int axis = 0; axis < 3; ++axis) {
    periodic[axis] = settings_.box.periodic[axis];
    length[axis] = settings_.box.hi[axis] - settings_.box.lo[axis];
    half_length[axis] = 0.5 * length[axis];
  }
  const std::size_t wall_count = walls_.size();
  const double wall_range = wall_range_m_;
  // Some wall may move, or the masks are not of this particle set: every particle is searched (against every
  // wall that the mask does not rule out).
  const bool masks_valid = wall_search_mask_.size() == n;
  const bool search_all = !all_walls_masked_ || !masks_valid;
  const std::uint32_t* search_mask = wall_search_mask_.data();
  const std::uint32_t* near_wall = near_wall_particles_.data();
  const ForceBlocks& blocks = blocks_;
  const std::size_t block_count = blocks.blocks;
  double* block_seconds = block_seconds_.data();  // sized by build_force_blocks
  const std::size_t chunk_count = (n + wall_load_chunk - 1) / wall_load_chunk;
  chunk_wall_loads_.resize(chunk_count * wall_count);
  WallLoad* chunk_loads = chunk_wall_loads_.data();
  std::exception_ptr wall_error;  // an exception must not leave an OpenMP region: keep the first, rethrow after
  std::size_t active = 0, pair_active = 0, overflows = 0;
  bool finite = true;
  const int region_threads = static_cast<int>(block_count);
#pragma omp parallel num_threads(region_threads) if (region_threads > 1) \
    reduction(+ : active, pair_active, overflows) reduction(&& : finite) \
    reduction(max : drift_max_displacement2) reduction(|| : drift_runaway)
  {
#ifdef _OPENMP
    const std::size_t thread = static_cast<std::size_t>(omp_get_thread_num());
    const std::size_t team = static_cast<std::size_t>(omp_get_num_threads());
#else
    const std::size_t thread = 0;
    const std::size_t team = 1;
#endif
    auto shift = [=](double& c, int axis) {
      if (!periodic[axis]) return;
      if (c > half_length[axis]) c -= length[axis];
      else if (c < -half_length[axis]) c += length[axis];
    };
    // x_i − x_j, minimum image (the scalar loop and the batch's pass 1 alike).
    auto separation = [=](std::uint32_t i, std::uint32_t j) AUGER_DEM_LAMBDA_INLINE -> Vec3 {
      Vec3 d = x[i] - x[j];
      shift(d.x, 0);
      shift(d.y, 1);
      shift(d.z, 2);
      return d;
    };
    // One pair: its force on the first particle and the torques on both into `result`, its history (entry k of
    // `pair_histories`) updated.
    // Returns false (history reset where needed) when the pair exerts no force. `memo_*`: R*^{1/3} of the last
    // JKR contact of this thread, one cube root per distinct R* (one in a monodisperse bed). Defined inside the
    // parallel region and capturing by value, so that the array pointers stay in registers instead of being
    // reloaded through the shared variables after every store.
    auto evaluate_pair = [=](PairHistories* pair_histories, std::size_t k, std::uint32_t i, std::uint32_t j,
                             PairOutput& result, double& memo_r_eff,
                             double& memo_cbrt_r_eff) AUGER_DEM_LAMBDA_INLINE -> bool {
      const Vec3 d = separation(i, j);
      const double dist2 = norm2(d);
      const double contact_distance = radius[i] + radius[j];
      const double reach = contact_distance + range;
      // Cheap rejection: squared distance first, no square root for pairs that do not touch.
      if (dist2 >= reach * reach || dist2 == 0.0 || (!Cohesive && dist2 >= contact_distance * contact_distance)) {
        if (!pair_histories->empty_at(k)) pair_histories->reset(k);
        return false;
      }
      const double dist = std::sqrt(dist2);
      const double inverse_dist = 1.0 / dist;
      ContactKinematics kin;
      kin.normal = d * inverse_dist;
      kin.overlap_m = contact_distance - dist;
      // R* = r_i r_j/(r_i + r_j), m* = m_i m_j/(m_i + m_j) (and 1/R* for JKR) from one shared division.
      const double mass_sum = mass[i] + mass[j];
      const double radius_product = radius[i] * radius[j];
      if constexpr (Cohesive) {
        const double inverse_all = 1.0 / (radius_product * contact_distance * mass_sum);
        kin.r_eff_m = radius_product * radius_product * mass_sum * inverse_all;
        kin.inverse_r_eff_per_m = contact_distance * contact_distance * mass_sum * inverse_all;
        kin.m_eff_kg = mass[i] * mass[j] * radius_product * contact_distance * inverse_all;
      } else {
        const double inverse_sums = 1.0 / (contact_distance * mass_sum);
        kin.r_eff_m = radius_product * mass_sum * inverse_sums;
        kin.m_eff_kg = mass[i] * mass[j] * contact_distance * inverse_sums;
      }
      const double lever_i = radius[i] - 0.5 * kin.overlap_m;
      const double lever_j = radius[j] - 0.5 * kin.overlap_m;
      // (v_i + ω_i × (−l_i n)) − (v_j + ω_j × (l_j n)) = (v_i − v_j) − (l_i ω_i + l_j ω_j) × n: one cross product.
    kin.velocity_m_s = (v[i] - v[j]) - cross(w[i] * lever_i + w[j] * lever_j, kin.normal);
      if constexpr (Rolling) {
        kin.angular_velocity_rad_s = w[i] - w[j];
        if (need_rolling_inertia) {
          const double ri = inertia[i] + mass[i] * radius[i] * radius[i];
          const double rj = inertia[j] + mass[j] * radius[j] * radius[j];
          kin.rolling_inertia_kg_m2 = ri * rj / (ri + rj);
        }
      }
      if constexpr (Cohesive) {
        if (kin.r_eff_m != memo_r_eff) {
          memo_r_eff = kin.r_eff_m;
          memo_cbrt_r_eff = std::cbrt(memo_r_eff);
        }
        kin.cbrt_r_eff = memo_cbrt_r_eff;
      } else {
        (void)memo_r_eff;
        (void)memo_cbrt_r_eff;
      }
      const PairModel& model =
          single_model ? models[0] : models[static_cast<std::size_t>(material[i]) * material_count + material[j]];
      ContactForce out;
      ContactHistory history = pair_histories->get(k);
      const bool touching = evaluate_contact(model, kin, dt, history, out);
      pair_histories->set(k, history);
      if (!touching) return false;
      const Vec3 lever_torque = cross(kin.normal, out.tangential_force_n);
      result.force_n = out.force_n;
      result.torque_first_nm = lever_torque * -lever_i;
      result.torque_second_nm = lever_torque * -lever_j;
      if constexpr (Rolling) {
        result.torque_first_nm += out.rolling_torque_nm;
        result.torque_second_nm -= out.rolling_torque_nm;
        if (out.rolling_force_n > 0.0) {  // own-spin rolling friction (EDEM standard), each particle from its own ω
          const Vec3 roll_i = w[i] - kin.normal * dot(kin.normal, w[i]);
          const Vec3 roll_j = w[j] - kin.normal * dot(kin.normal, w[j]);
          result.torque_first_nm -= normalized_or_zero(roll_i) * (out.rolling_force_n * radius[i]);
          result.torque_second_nm -= normalized_or_zero(roll_j) * (out.rolling_force_n * radius[j]);
        }
      }
      return true;
    };
    double memo_r_eff = -1.0, memo_cbrt_r_eff = 0.0;
    // The batch's memo of R*^{1/3}, keyed by the pair's radii and masses.
    double memo_radius_i = -1.0, memo_radius_j = -1.0, memo_mass_i = -1.0, memo_mass_j = -1.0;
    double memo_batch_cbrt_r_eff = 0.0;
    detail::PairBatch batch;  // ~17 kB of this thread's stack, filled per run of pairs
    std::vector<WallContact>& buffer = thread_wall_buffers_[thread];
    constexpr std::size_t kLanes = detail::PairBatch::kLanes;
    std::uint32_t pair_of[kLanes], slot_of[kLanes], apart[kLanes];
    // Several pair models in a run: each pair's model, its lane, the groups of lanes, pass 1's moved separations.
    std::uint32_t model_of[kLanes], position_of[kLanes], group_model[kLanes];
    std::size_t group_end[kLanes];
    unsigned char assigned[kLanes];
    alignas(64) double moved[kLanes];
    // The batch kernels on the pairs pair_of[0, m): their inputs (the histories from `store`, entries
    // slot_of[0, m)) gathered into `batch` in pair order, then evaluated with each pair's model: one kernel call
    // when the run holds one model (every run of a one-material bed, the particle pairs of a conveyor), else one
    // per model on the lanes regrouped by model, the results put back in pair order.
    // cppcheck-suppress passedByValue ; by value: its pointers stay in registers
    auto gather_and_evaluate = [&](std::size_t m, const HistoryStore store) AUGER_DEM_LAMBDA_INLINE {
      bool uniform = true;
      if (!single_model) {
        for (std::size_t q = 0; q < m; ++q) {
          const std::size_t k = pair_of[q];
          model_of[q] = static_cast<std::uint32_t>(static_cast<std::size_t>(material[first[k]]) * material_count +
                                                   static_cast<std::size_t>(material[second[k]]));
          uniform = uniform && model_of[q] == model_of[0];
        }
      }
      for (std::size_t q = 0; q < m; ++q) {
        const std::size_t k = pair_of[q];
        const std::size_t l = q;  // the lane (regrouped after the gather when the run holds several models)
        const std::uint32_t i = first[k], j = second[k];
        batch.radius_i[l] = radius[i];
        batch.radius_j[l] = radius[j];
        batch.mass_i[l] = mass[i];
        batch.mass_j[l] = mass[j];
        const Vec3 dv = v[i] - v[j];
        batch.dvx[l] = dv.x;
        batch.dvy[l] = dv.y;
        batch.dvz[l] = dv.z;
        batch.wix[l] = w[i].x;
        batch.wiy[l] = w[i].y;
        batch.wiz[l] = w[i].z;
        batch.wjx[l] = w[j].x;
        batch.wjy[l] = w[j].y;
        batch.wjz[l] = w[j].z;
        const std::size_t slot = slot_of[q];
        const Vec3& spring = store.springs[slot];
        batch.spring_x[l] = spring.x;
        batch.spring_y[l] = spring.y;
        batch.spring_z[l] = spring.z;
        if (epsd_batch) {
          // The rolling spring and I_r (1/I_r = Σ 1/(I_k + m_k r_k²)) as evaluate_pair forms it.
          const Vec3 rolling_spring = store.colds != nullptr ? store.colds[slot].rolling_spring_torque_nm : Vec3{};
          batch.rolling_x[l] = rolling_spring.x;
          batch.rolling_y[l] = rolling_spring.y;
          batch.rolling_z[l] = rolling_spring.z;
          const double ri = inertia[i] + mass[i] * radius[i] * radius[i];
          const double rj = inertia[j] + mass[j] * radius[j] * radius[j];
          batch.rolling_inertia[l] = ri * rj / (ri + rj);
        }
        if constexpr (Cohesive) {
          batch.history_touching[l] = store.states[slot].touching;
          batch.contact_radius[l] = store.states[slot].contact_radius_m;
          // R*^{1/3}, one cube root per distinct (r_i, r_j, m_i, m_j) in a row (R* as evaluate_pair forms it).
          if (radius[i] != memo_radius_i || radius[j] != memo_radius_j || mass[i] != memo_mass_i ||
              mass[j] != memo_mass_j) {
            memo_radius_i = radius[i];
            memo_radius_j = radius[j];
            memo_mass_i = mass[i];
            memo_mass_j = mass[j];
            const double contact_distance = radius[i] + radius[j];
            const double radius_product = radius[i] * radius[j];
            const double mass_sum = mass[i] + mass[j];
            const double inverse_all = 1.0 / (radius_product * contact_distance * mass_sum);
            memo_batch_cbrt_r_eff = std::cbrt(radius_product * radius_product * mass_sum * inverse_all);
          }
          batch.cbrt_r_eff[l] = memo_batch_cbrt_r_eff;
        }
      }
      if (uniform) {
        detail::evaluate_pair_batch(batch_constants[single_model || m == 0 ? 0 : model_of[0]], batch, 0, m);
        return;
      }
      // Several models: the lanes grouped by model in order of first appearance (position_of), one kernel call
      // per group, the results put back in pair order.
      std::size_t groups = 0, filled = 0;
      for (std::size_t q = 0; q < m; ++q) assigned[q] = 0;
      for (std::size_t q0 = 0; q0 < m; ++q0) {
        if (assigned[q0] != 0) continue;
        const std::uint32_t model = model_of[q0];
        for (std::size_t q = q0; q < m; ++q) {
          if (assigned[q] != 0 || model_of[q] != model) continue;
          assigned[q] = 1;
          position_of[q] = static_cast<std::uint32_t>(filled++);
        }
        group_model[groups] = model;
        group_end[groups++] = filled;
      }
      auto to_groups = [&](auto* lanes) {
        for (std::size_t q = 0; q < m; ++q) std::memcpy(&moved[position_of[q]], &lanes[q], sizeof(double));
        std::memcpy(lanes, moved, m * sizeof(double));
      };
      auto to_pair_order = [&](auto* lanes) {
        for (std::size_t q = 0; q < m; ++q) std::memcpy(&moved[q], &lanes[position_of[q]], sizeof(double));
        std::memcpy(lanes, moved, m * sizeof(double));
      };
      for (double* lanes : {batch.dx, batch.dy, batch.dz, batch.dist2, batch.radius_i, batch.radius_j, batch.mass_i,
                            batch.mass_j, batch.dvx, batch.dvy, batch.dvz, batch.wix, batch.wiy, batch.wiz, batch.wjx,
                            batch.wjy, batch.wjz, batch.spring_x, batch.spring_y, batch.spring_z, batch.rolling_x,
                            batch.rolling_y, batch.rolling_z, batch.rolling_inertia, batch.contact_radius,
                            batch.cbrt_r_eff}) {
        to_groups(lanes);
      }
      to_groups(batch.history_touching);
      std::size_t begin_lane = 0;
      for (std::size_t group = 0; group < groups; ++group) {
        detail::evaluate_pair_batch(batch_constants[group_model[group]], batch, begin_lane, group_end[group]);
        begin_lane = group_end[group];
      }
      for (double* lanes : {batch.fx, batch.fy, batch.fz, batch.tix, batch.tiy, batch.tiz, batch.tjx, batch.tjy,
                            batch.tjz, batch.spring_x, batch.spring_y, batch.spring_z, batch.rolling_x, batch.rolling_y,
                            batch.rolling_z, batch.contact_radius}) {
        to_pair_order(lanes);
      }
      to_pair_order(batch.state);
    };
    // Lane s's outcome into entry `slot` of `store` (flag and history); true when the pair has a force.
    // cppcheck-suppress passedByValue ; by value: its pointers stay in registers
    auto store_lane = [&](std::size_t s, std::size_t slot, const HistoryStore store) AUGER_DEM_LAMBDA_INLINE -> bool {
      if (batch.state[s] != detail::lane_contact) {
        store.active[slot] = 0;
        if (batch.state[s] == detail::lane_separated) store.histories->reset(slot);
        return false;
      }
      store.active[slot] = 1;
      store.springs[slot] = Vec3{batch.spring_x[s], batch.spring_y[s], batch.spring_z[s]};
      if (epsd_batch && store.colds != nullptr) {
        store.colds[slot].rolling_spring_torque_nm = Vec3{batch.rolling_x[s], batch.rolling_y[s], batch.rolling_z[s]};
      }
      if constexpr (Cohesive) {
        // A Hertz pair model among JKR ones keeps its state as the scalar Hertz branch does.
        if (single_model || batch_constants[model_of[s]].law == detail::BatchLaw::jkr_mindlin) {
          store.states[slot].touching = 1;
          store.states[slot].contact_radius_m = batch.contact_radius[s];
        }
      }
      return true;
    };
    // Pass 1 of a run of pairs, without a data-dependent branch (the distance test is unpredictable): pair
    // pair_index[q] (q itself when null), history entry q of `store`, q in [q0, q1), goes to the batch when near
    // (within the contact distance for Hertz, the break-off reach for JKR; NaN counts as near, to be caught by
    // the finite check), to `apart` when out of reach and it may hold a history; returns the lanes, `apart_count`
    // set. (The arrays by value, so that their pointers stay in registers across the stores to the flags.)
    auto select_near = [&batch, &pair_of, &slot_of, &apart, first, second, radius, range, inactive_histories_empty,
                        separation](std::size_t q0, std::size_t q1, const std::uint32_t* pair_index,
                                    // cppcheck-suppress passedByValue ; by value: its pointers stay in registers
                                    const HistoryStore store, std::size_t& apart_count) AUGER_DEM_LAMBDA_INLINE
        -> std::size_t {
      std::size_t m = 0;
      apart_count = 0;
      for (std::size_t q = q0; q < q1; ++q) {
        const std::uint32_t k = pair_index != nullptr ? pair_index[q] : static_cast<std::uint32_t>(q);
        const auto slot = static_cast<std::uint32_t>(q);
        const std::uint32_t i = first[k], j = second[k];
        const Vec3 d = separation(i, j);
        const double dist2 = norm2(d);
        const double contact_distance = radius[i] + radius[j];
        const double reach = Cohesive ? contact_distance + range : contact_distance;
        const bool near = (!(dist2 >= reach * reach)) & (dist2 != 0.0);
        batch.dx[m] = d.x;
        batch.dy[m] = d.y;
        batch.dz[m] = d.z;
        batch.dist2[m] = dist2;
        pair_of[m] = k;
        slot_of[m] = slot;
        m += near ? 1 : 0;
        apart[apart_count] = slot;
        const bool may_hold_history = (!inactive_histories_empty) | (store.active[slot] != 0);  // no branch
        apart_count += ((!near) & may_hold_history) ? 1 : 0;
      }
      for (std::size_t q = 0; q < apart_count; ++q) {
        const std::size_t slot = apart[q];
        store.active[slot] = 0;
        if (!store.histories->empty_at(slot)) store.histories->reset(slot);
      }
      return m;
    };
    // Phase 1, per block: gravity, the incoming cross pairs, the own and outgoing cross pairs (pair order), the
    // walls. A cross pair (its particles in two blocks) is evaluated by both blocks' threads, each with its own
    // copy of the history (the first particle's block the list's, the second's ForceBlocks::incoming_history):
    // the same operations on the same values, so the copies stay equal and no thread writes what another reads
    // in this phase; each adds the pair's force to its own particle only.
    for (std::size_t b = thread; b < block_count; b += team) {
#ifdef _OPENMP
      const double started_s = block_count > 1 ? omp_get_wtime() : 0.0;
#endif
      const std::size_t begin = blocks.particle_start[b], end = blocks.particle_start[b + 1];
      for (std::size_t i = begin; i < end; ++i) {
        force[i] = g * mass[i];
        torque[i] = Vec3{};
      }
      // The wall loads of this block's chunks (it owns them whole: its bounds are multiples of the chunk, or n;
      // an empty block owns none).
      if (wall_count > 0 && begin < end) std::fill(chunk_loads + begin / wall_load_chunk * wall_count,
                chunk_loads + (end + wall_load_chunk - 1) / wall_load_chunk * wall_count, WallLoad{});
      // Incoming cross pairs first: their first particles lie in earlier blocks, so in the list they come
      // before every pair of this block (the serial summation order).
      const std::size_t incoming_begin = blocks.incoming_start[b], incoming_end = blocks.incoming_start[b + 1];
      if (batched) {
        for (std::size_t c0 = incoming_begin; c0 < incoming_end; c0 += kLanes) {
          std::size_t apart_count = 0;
          const std::size_t m =
              select_near(c0, std::min(c0 + kLanes, incoming_end), incoming, incoming_store, apart_count);
          gather_and_evaluate(m, incoming_store);
          for (std::size_t s = 0; s < m; ++s) {
            if (!store_lane(s, slot_of[s], incoming_store)) continue;
            const std::uint32_t j = second[pair_of[s]];
            const std::size_t l = s;  // the lanes are in pair order
            force[j] -= Vec3{batch.fx[l], batch.fy[l], batch.fz[l]};
            torque[j] += Vec3{batch.tjx[l], batch.tjy[l], batch.tjz[l]};
          }
        }
      } else {
        for (std::size_t c = incoming_begin; c < incoming_end; ++c) {
          const std::size_t k = incoming[c];
          PairOutput result;
          const bool touching =
              evaluate_pair(incoming_histories, c, first[k], second[k], result, memo_r_eff, memo_cbrt_r_eff);
          incoming_active[c] = touching ? 1 : 0;
          if (!touching) continue;
          const std::uint32_t j = second[k];
          force[j] -= result.force_n;
          torque[j] += result.torque_second_nm;
        }
      }
      if (batched) {
        // Hertz– or JKR–Mindlin: the block's pairs in runs of up to kLanes. Pass 1 (select_near) finds the
        // pairs within reach (the others lose their history), the kernel evaluates them several at once
        // (pair_batch.cpp, the same bits as evaluate_pair), pass 2 stores and adds in pair order (the lanes are
        // the near pairs in pair order), so every sum adds the same terms in the same order as the scalar loop.
        const std::size_t pair_end = blocks.pair_start[b + 1];
        for (std::size_t k0 = blocks.pair_start[b]; k0 < pair_end; k0 += kLanes) {
          std::size_t apart_count = 0;
          const std::size_t m = select_near(k0, std::min(k0 + kLanes, pair_end), nullptr, own_store, apart_count);
          gather_and_evaluate(m, own_store);
          for (std::size_t s = 0; s < m; ++s) {
            const std::size_t k = pair_of[s];
            if (!store_lane(s, k, own_store)) continue;
            ++pair_active;
            const std::uint32_t i = first[k], j = second[k];
            PairOutput result;
            const std::size_t l = s;  // the lanes are in pair order
            result.force_n = Vec3{batch.fx[l], batch.fy[l], batch.fz[l]};
            result.torque_first_nm = Vec3{batch.tix[l], batch.tiy[l], batch.tiz[l]};
            result.torque_second_nm = Vec3{batch.tjx[l], batch.tjy[l], batch.tjz[l]};
            if (keep_outputs) output[k] = result;
            force[i] += result.force_n;
            torque[i] += result.torque_first_nm;
            if (j >= end) continue;  // cross pair: its second particle's block adds the rest
            force[j] -= result.force_n;
            torque[j] += result.torque_second_nm;
          }
        }
      } else {
        for (std::size_t k = blocks.pair_start[b]; k < blocks.pair_start[b + 1]; ++k) {
          const std::uint32_t i = first[k], j = second[k];
          // Evaluated into a local and stored once (remove_particles reads the record): adding from the stored
          // record would reload what was just written, a store-to-load forwarding stall on every contact.
          PairOutput result;
          const bool touching = evaluate_pair(histories, k, i, j, result, memo_r_eff, memo_cbrt_r_eff);
          active_of[k] = touching ? 1 : 0;
          if (!touching) continue;
          ++pair_active;
          if (keep_outputs) output[k] = result;
          force[i] += result.force_n;
          torque[i] += result.torque_first_nm;
          if (j >= end) continue;  // cross pair: its second particle's block adds the rest
          force[j] -= result.force_n;
          torque[j] += result.torque_second_nm;
        }
      }
      if (wall_count > 0) {
        auto walls_of = [&](std::size_t i) {
          WallLoad* local_loads = chunk_loads + i / wall_load_chunk * wall_count;
          std::uint32_t* keys = &wall_slot_key_[i * wall_slots];
          ContactHistory* slots = &wall_slot_history_[i * wall_slots];
          const std::uint32_t mask = masks_valid ? search_mask[i] : ~0U;
          Vec3 f = force[i], t = torque[i];
          unsigned seen = 0;
          for (std::size_t wi = 0; wi < wall_count; ++wi) {
            if (wi < 32 && masked_wall_[wi] && !(mask & (1U << wi))) continue;  // out of reach until the next build
            buffer.clear();
            walls_[wi]->find_contacts(x[i], radius[i], wall_range, buffer);
            const PairModel& model = pair_models_[pair_index(material[i], walls_[wi]->material_id())];
            for (const WallContact& c : buffer) {
              const std::uint32_t key =
                  (static_cast<std::uint32_t>(wi) << 16) + static_cast<std::uint32_t>(c.patch) + 1U;
              int slot = -1;
              for (int s = 0; s < wall_slots; ++s) {
                if (keys[s] == key) { slot = s; break; }
              }
              ContactHistory scratch;
              ContactHistory& history = slot >= 0 ? slots[slot] : scratch;
              ContactKinematics kin;
              kin.normal = c.normal;
              kin.overlap_m = radius[i] - c.distance;
              kin.r_eff_m = radius[i];
              kin.m_eff_kg = mass[i];
              // Both velocities at the wall's contact point (distance `c.distance` from the centre), so that a
              // sphere moving rigidly with the wall has zero relative velocity.
              const double lever = c.distance;
              kin.velocity_m_s = v[i] + cross(w[i], c.normal * -lever) - c.velocity;
              kin.angular_velocity_rad_s = w[i] - wall_spin_[wi];
              kin.rolling_inertia_kg_m2 = inertia[i] + mass[i] * radius[i] * radius[i];
              ContactForce out;
              const bool touching = evaluate_contact(model, kin, dt, history, out);
              if (slot < 0 && !is_default(scratch)) {
                for (int s = 0; s < wall_slots; ++s) {
                  if (keys[s] == 0U && !(seen & (1U << s))) { slot = s; break; }
                }
                if (slot >= 0) {
                  keys[slot] = key;
                  slots[slot] = scratch;
                } else {
                  ++overflows;  // every slot taken: this contact goes on without memory (counted, see docs/dem.md)
                }
              }
              if (slot >= 0) seen |= 1U << slot;
              if (!touching) continue;
              ++active;
              f += out.force_n;
              t += cross(c.normal, out.tangential_force_n) * -lever + out.rolling_torque_nm;
              if (out.rolling_force_n > 0.0) {
                const Vec3 roll = w[i] - c.normal * dot(c.normal, w[i]);
                t -= normalized_or_zero(roll) * (out.rolling_force_n * radius[i]);
              }
              local_loads[wi].force_n -= out.force_n;
              local_loads[wi].torque_about_origin_nm -= cross(c.point, out.force_n);
            }
          }
          bool any_key = false;
          for (int s = 0; s < wall_slots; ++s) any_key = any_key || keys[s] != 0U;
          if (any_key) {
            for (int s = 0; s < wall_slots; ++s) {
              if (keys[s] != 0U && (!(seen & (1U << s)) || is_default(slots[s]))) {
                keys[s] = 0U;
                slots[s] = ContactHistory{};
              }
            }
          }
          force[i] = f;
          torque[i] = t;
        };
        try {
          if (search_all) {
            for (std::size_t i = begin; i < end; ++i) walls_of(i);
          } else {
            for (std::size_t q = blocks.near_wall_start[b]; q < blocks.near_wall_start[b + 1]; ++q) walls_of(near_wall[q]);
          }
        } catch (...) {
#pragma omp critical(auger_dem_wall_error)
          if (!wall_error) wall_error = std::current_exception();
        }
      }
#ifdef _OPENMP
      if (block_count > 1) block_seconds[b] += omp_get_wtime() - started_s;  // block b is this thread's alone
#endif
    }
    // Phase 2, per block: the half kick (and the next step's drift). It moves the block's particles, which other
    // blocks' threads read in phase 1 (their cross pairs): after the barrier no thread reads another block's.
    if (kick_half_step) {
#pragma omp barrier
      // The kick of one range of particles: this step's second half kick and, with `drift` (std::true_type or
      // std::false_type: two loops, no test per particle), the next step's first half kick and drift (the two
      // half kicks share their quotients: the same bits as two divisions each). Captures by value (as
      // evaluate_pair) and returns the range's reductions, so that nothing is reloaded through the region's
      // shared variables after each store. With `claiming`, one of the lines in `claim` is claimed for writing
      // every claim.every particles.
      struct Claim {
        const char* array[3];
        std::size_t bytes, every;  // bytes of each array's span; particles per claimed line
        std::size_t next_array, next_offset, since;
      };
      struct KickResult {
        bool finite = true, runaway = false;
        double max_displacement2 = 0.0;
      };
      auto kick_range = [=](std::size_t lo, std::size_t hi, auto drift, auto claiming,
                            Claim& claim) AUGER_DEM_LAMBDA_INLINE -> KickResult {
        KickResult r;
        std::size_t next_array = claim.next_array, next_offset = claim.next_offset, since = claim.since;
        for (std::size_t i = lo; i < hi; ++i) {
          if constexpr (decltype(claiming)::value) {
            if (next_array < 3 && ++since >= claim.every) {
              since = 0;
              prefetch_for_write(claim.array[next_array] + next_offset);
              next_offset += kCacheLineBytes;
              if (next_offset >= claim.bytes) next_offset = 0, ++next_array;
            }
          }
          const double kick_v = half / mass[i], kick_w = half / inertia[i];
          const Vec3 f = force[i], t = torque[i];
          v[i] += f * kick_v;
          w[i] += t * kick_w;
          r.finite = r.finite && std::isfinite(x[i].x + x[i].y + x[i].z + v[i].x + v[i].y + v[i].z);
          if constexpr (decltype(drift)::value) {
            v[i] += f * kick_v;
            w[i] += t * kick_w;
            drifted_x[i] += v[i] * drift_dt;
            r.runaway = r.runaway || norm2(v[i]) > runaway_factor2 * radius[i] * radius[i];
            if (have_reference) {
              r.max_displacement2 = std::max(r.max_displacement2, norm2(drifted_x[i] - reference[i]));
            }
          }
        }
        claim.next_array = next_array, claim.next_offset = next_offset, claim.since = since;
        return r;
      };
      // A block's kick: the particles that other blocks read come last. Their lines are shared with the reader's
      // cache, and a store to a shared line waits for the other copies to be invalidated (in slow periods of
      // the host ~3x the kick of an unshared particle on the 20k bed, measured): while the rest of the block is
      // kicked, the span's lines of velocity, spin and position are claimed for writing, spread evenly (claimed
      // in a burst they help less). Every particle's kick is independent of the others' and the reductions are
      // max, and, or: the order changes no result.
      auto kick_block = [=](std::size_t begin, std::size_t end, std::size_t shared_begin, std::size_t shared_end,
                            auto drift) AUGER_DEM_LAMBDA_INLINE -> KickResult {
        Claim claim{{reinterpret_cast<const char*>(v + shared_begin), reinterpret_cast<const char*>(w + shared_begin),
                     reinterpret_cast<const char*>(x + shared_begin)},
                    (shared_end - shared_begin) * sizeof(Vec3), 1, 3, 0, 0};
        if (shared_end == shared_begin) return kick_range(begin, end, drift, std::false_type{}, claim);
        claim.next_array = 0;
        const std::size_t lines = 3 * (claim.bytes / kCacheLineBytes + 1);
        claim.every = std::max<std::size_t>(1, (end - begin - (shared_end - shared_begin)) / lines);
        const KickResult a = kick_range(begin, shared_begin, drift, std::true_type{}, claim);
        const KickResult b = kick_range(shared_end, end, drift, std::true_type{}, claim);
        const KickResult c = kick_range(shared_begin, shared_end, drift, std::false_type{}, claim);
        return {a.finite && b.finite && c.finite, a.runaway || b.runaway || c.runaway,
                std::max({a.max_displacement2, b.max_displacement2, c.max_displacement2})};
      };
      for (std::size_t b = thread; b < block_count; b += team) {
        const std::size_t begin = blocks.particle_start[b], end = blocks.particle_start[b + 1];
        const std::size_t shared_begin = block_count > 1 ? blocks.shared_start[b] : begin;
        const std::size_t shared_end = block_count > 1 ? blocks.shared_end[b] : begin;
        const KickResult r = drift_next ? kick_block(begin, end, shared_begin, shared_end, std::true_type{})
                                        : kick_block(begin, end, shared_begin, shared_end, std::false_type{});
        finite = finite && r.finite;
        drift_runaway = drift_runaway || r.runaway;
        drift_max_displacement2 = std::max(drift_max_displacement2, r.max_displacement2);
      }
    }
  }
  if (wall_error) std::rethrow_exception(wall_error);
  // Wall loads: the chunks' sums in chunk order, each chunk summed in particle order by one thread, so that
  // the totals depend neither on the thread count nor on the (measured, varying) block bounds.
  for (std::size_t c = 0; c < chunk_count; ++c) {
    for (std::size_t wi = 0; wi < wall_count; ++wi) {
      wall_loads_[wi].force_n += chunk_loads[c * wall_count + wi].force_n;
      wall_loads_[wi].torque_about_origin_nm += chunk_loads[c * wall_count + wi].torque_about_origin_nm;
    }
  }
  wall_slot_overflows_ += overflows;
  next_drift_done_ = kick_half_step && drift_next;
  next_drift_max_displacement2_ = drift_max_displacement2;
  next_drift_runaway_ = drift_runaway;
  all_finite = finite;
  active_pair_contacts_ = pair_active;
  return active + pair_active;
}

bool Simulation::compute_forces(double history_dt_s, bool kick_half_step, bool drift_next) {
  for (auto& wall : walls_) wall->set_time(time_);
  const std::size_t n = particles_.size();
#ifdef _OPENMP
  const std::size_t threads = n >= settings_.parallel_threshold ? static_cast<std::size_t>(step_threads()) : 1;
#else
  const std::size_t threads = 1;
#endif
  const std::size_t blocks = std::max<std::size_t>(1, std::min(threads, n));
  if (blocks_.blocks != blocks || blocks_.list_version != list_version_ || blocks_.particles != n) {
    build_force_blocks(blocks);
  }
  const std::size_t wall_count = walls_.size();
  for (auto& load : wall_loads_) load = WallLoad{};
  wall_spin_.resize(wall_count);
  for (std::size_t wi = 0; wi < wall_count; ++wi) wall_spin_[wi] = walls_[wi]->angular_velocity_rad_s();
  // Per-thread scratch, allocated once (not per step or contact).
  if (thread_wall_buffers_.size() < blocks) thread_wall_buffers_.resize(blocks);
  bool cohesive = false;
  for (const PairModel& model : pair_models_) cohesive = cohesive || model.cohesive();
  const bool rolling = settings_.model.rolling != RollingLaw::none;
  bool finite = true;
  std::size_t active = 0;
  if (cohesive) {
    active = rolling ? force_pass<true, true>(history_dt_s, kick_half_step, drift_next, finite)
                     : force_pass<true, false>(history_dt_s, kick_half_step, drift_next, finite);
  } else {
    active = rolling ? force_pass<false, true>(history_dt_s, kick_half_step, drift_next, finite)
                     : force_pass<false, false>(history_dt_s, kick_half_step, drift_next, finite);
  }
  active_contacts_ = active;
  inactive_history_empty_version_ = cohesive ? static_cast<std::size_t>(-1) : list_version_;
  return finite;
}

void Simulation::step() { advance(false); }

int Simulation::step_threads() const {
#ifdef _OPENMP
  return step_threads_ > 0 ? step_threads_ : std::max(1, omp_get_max_threads());
#else
  return 1;
#endif
}

void Simulation::advance(bool drift_next) {
  if (!initialized_) initialize();
  const std::size_t n = particles_.size();
#ifdef _OPENMP
  // This step's threads: the whole team, or one where the governor measured the team slower (a shared machine).
  const int team = std::max(1, omp_get_max_threads());
  const bool governed = settings_.adaptive_threads && team > 1 && n >= settings_.parallel_threshold;
  step_threads_ = governed ? thread_governor_.threads(team) : team;
  const double step_started_s = governed ? omp_get_wtime() : 0.0;
#endif
  const double half = 0.5 * dt_;
  auto& x = particles_.position_m;
  auto& v = particles_.velocity_m_s;
  auto& w = particles_.angular_velocity_rad_s;
  const auto& f = particles_.force_n;
  const auto& t = particles_.torque_nm;
  const auto& m = particles_.mass_kg;
  const auto& inertia = particles_.inertia_kg_m2;
  const double dt = dt_;
  const std::size_t parallel_threshold = settings_.parallel_threshold;
  // Velocity Verlet (Swope et al. 1982): half kick, drift, forces, half kick. Spheres: ω̇ = τ/I. The drift
  // also finds the largest displacement since the last list build (the list's needs_rebuild, fused and
  // parallel); the second half kick is fused into the force pass (per block, after its forces are complete).
  const auto& reference = list_.reference_positions();
  const auto& radius = particles_.radius_m;
  const bool have_reference = reference.size() == n;
  // |v| dt > k r  <=>  |v|^2 > (k / dt)^2 r^2: one multiply per sphere, no division in the loop
  const double runaway_factor2 = kMaxStepOverRadius * kMaxStepOverRadius / (dt * dt);
  double max_displacement2 = 0.0;
  bool runaway = false;
  if (next_drift_done_) {  // the last force pass made this drift (run_steps)
    next_drift_done_ = false;
    max_displacement2 = next_drift_max_displacement2_;
    runaway = next_drift_runaway_;
  } else {
#pragma omp parallel for schedule(static) num_threads(step_threads()) reduction(max : max_displacement2) \
    reduction(|| : runaway) if (n >= parallel_threshold && step_threads() > 1)
    for (std::ptrdiff_t ii = 0; ii < static_cast<std::ptrdiff_t>(n); ++ii) {
      const std::size_t i = static_cast<std::size_t>(ii);
      v[i] += f[i] * (half / m[i]);
      w[i] += t[i] * (half / inertia[i]);
      x[i] += v[i] * dt;
      runaway = runaway || norm2(v[i]) > runaway_factor2 * radius[i] * radius[i];
      if (have_reference) max_displacement2 = std::max(max_displacement2, norm2(x[i] - reference[i]));
    }
  }
  time_ += dt_;
  // A sphere that moves more than half its radius in one step outruns the contact detection: it can pass through a
  // wall or another sphere (it would leave the domain) and its contact forces are no longer resolved in time.
  // A physical flow never does this at a Rayleigh-limited step (the speed would be ~0.5 r / dt, tens of m/s);
  // it is the signature of an energy blow-up, so the run stops here with a diagnosis instead of going on.
  if (runaway) throw_runaway_particle();
  const double skin = list_.skin();
  // Same test as NeighborList::needs_rebuild: some particle moved more than skin/2 (NaN compares false, and
  // is caught by the finite check below).
  // Same test for the masked moving walls (the screw): rebuilt before their surface can have moved skin/2.
  const bool walls_moved = masked_wall_speed_m_s_ * (time_ - wall_mask_time_s_) > 0.5 * skin;
  if (force_rebuild_ || !have_reference || max_displacement2 > 0.25 * skin * skin || walls_moved) {
    const bool periodic_sort = settings_.sort_every_rebuilds > 0 &&
                               rebuilds_ % static_cast<std::size_t>(settings_.sort_every_rebuilds) == 0;
    rebuild(force_sort_ || periodic_sort);
    force_rebuild_ = false;
    force_sort_ = false;
  }
  const bool finite = compute_forces(dt_, true, drift_next);
  const std::size_t n_after = particles_.size();  // an outlet rebuild may have removed particles
  if (!finite) {
    // Rare path: name the first particle that blew up (serial scan) and the step.
    std::size_t bad = 0;
    while (bad < n_after && std::isfinite(x[bad].x + x[bad].y + x[bad].z + v[bad].x + v[bad].y + v[bad].z)) ++bad;
    const std::string who = bad < n_after ? "particle " + std::to_string(particles_.id[bad]) : "a particle";
    throw NumericalError("DEM step " + std::to_string(static_cast<long long>(std::llround(time_ / dt_))) + " at t = " +
                         format_value(time_) + " s: " + who +
                         " got a non-finite position or velocity. Likely cause: a time step too large for the "
                         "contact stiffness (now " + format_value(dt_) + " s; lower rayleigh_fraction or time_step_s) "
                         "or particles created deeply overlapping; the last checkpoint written before this time is "
                         "still good");
  }
#ifdef _OPENMP
  if (governed) thread_governor_.record(omp_get_wtime() - step_started_s);
#endif
}

void Simulation::throw_runaway_particle() const {
  const auto& v = particles_.velocity_m_s;
  const auto& r = particles_.radius_m;
  std::size_t worst = 0;
  double worst_ratio = -1.0;
  for (std::size_t i = 0; i < particles_.size(); ++i) {  // rare path: serial scan for the fastest sphere in radii per step
    const double ratio = std::sqrt(norm2(v[i])) * dt_ / r[i];
    if (ratio > worst_ratio) worst_ratio = ratio, worst = i;
  }
  const auto& p = particles_.position_m[worst];
  throw NumericalError("DEM step " + std::to_string(static_cast<long long>(std::llround(time_ / dt_))) + " at t = " + format_value(time_) +
                       " s: particle " + std::to_string(particles_.id[worst]) + " at (" + format_value(p.x) + ", " + format_value(p.y) + ", " +
                       format_value(p.z) + ") m moves " + format_value(worst_ratio) + " of its radius per step (speed " +
                       format_value(std::sqrt(norm2(v[worst]))) + " m/s, time step " + format_value(dt_) + " s; the limit is " +
                       format_value(kMaxStepOverRadius) + "): an energy blow-up, the contact detection can no longer follow it. "
                       "Likely cause: a time step too large for the contact stiffness (lower rayleigh_fraction or time_step_s), "
                       "particles created deeply overlapping, or a wall moving too fast; the last checkpoint written before this "
                       "time is still good");
}

void Simulation::run_steps(std::size_t steps) {
  try {
    for (std::size_t s = 0; s < steps; ++s) advance(s + 1 < steps);
  } catch (...) {
    next_drift_done_ = false;  // a failed step leaves no drift pending
    throw;
  }
}

void Simulation::run_until(double time_s) {
  if (!initialized_) initialize();
  while (time_ + 0.5 * dt_ < time_s) step();
}

double Simulation::kinetic_energy_j() const {
  double e = 0.0;
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    e += 0.5 * particles_.mass_kg[i] * norm2(particles_.velocity_m_s[i]) +
         0.5 * particles_.inertia_kg_m2[i] * norm2(particles_.angular_velocity_rad_s[i]);
  }
  return e;
}

}  // namespace auger::dem
