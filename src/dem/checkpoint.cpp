// Binary, versioned checkpoint of the DEM state. Layout (little-endian host order, checked by a marker):
//   magic "AUGERDEM" | u32 version | u32 0x01020304 | f64 time | f64 dt | u32 next_id | u64 rebuilds
//   f64 removed mass | u64 removed count
//   u64 n | per particle: 15 f64 (x, v, ω, F, τ), 3 f64 (R, m, I), i32 material, u32 id
//   u64 pair count | per pair: u32 lower id, u32 higher id, history (oriented from the lower id)
//   per particle: wall_slots × (u32 key, history)
//   history = the fields of `for_each_history_field` in its order (contact_model.hpp): Vec3 as 3 f64, u32, f64
//   (version 2: ξ or T, M_k, touching, tangential stage, a, T*, T**; version 1 lacked the stage, T* and T**)
//   u64 FNV-1a hash of everything before it.
#include <cmath>
#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "auger/core/atomic_file.hpp"
#include "auger/core/error.hpp"
#include "auger/dem/simulation.hpp"

namespace auger::dem {
namespace {

constexpr char magic[8] = {'A', 'U', 'G', 'E', 'R', 'D', 'E', 'M'};
constexpr std::uint32_t format_version = 2;
constexpr std::uint32_t byte_order_marker = 0x01020304U;

class Writer {
 public:
  template <typename T>
  void put(const T& value) {
    const auto* bytes = reinterpret_cast<const unsigned char*>(&value);
    buffer_.insert(buffer_.end(), bytes, bytes + sizeof(T));
  }
  void put_vec(const Vec3& v) { put(v.x), put(v.y), put(v.z); }
  void put_field(const Vec3& v) { put_vec(v); }
  void put_field(std::uint32_t v) { put(v); }
  void put_field(double v) { put(v); }
  void put_history(ContactHistory h) {
    for_each_history_field(h, [this](const char*, const auto& field) { put_field(field); });
  }
  std::vector<unsigned char>& bytes() { return buffer_; }

 private:
  std::vector<unsigned char> buffer_;
};

class Reader {
 public:
  Reader(const std::vector<unsigned char>& bytes, std::size_t end, std::string path)
      : bytes_(bytes), end_(end), path_(std::move(path)) {}
  template <typename T>
  T get() {
    if (position_ + sizeof(T) > end_) {
      throw IoError("checkpoint '" + path_ + "' is truncated at byte " + std::to_string(position_) +
                    "; write it again from the run");
    }
    T value;
    std::memcpy(&value, bytes_.data() + position_, sizeof(T));
    position_ += sizeof(T);
    return value;
  }
  Vec3 get_vec() {
    const double x = get<double>(), y = get<double>(), z = get<double>();
    return {x, y, z};
  }
  void get_field(Vec3& v) { v = get_vec(); }
  void get_field(std::uint32_t& v) { v = get<std::uint32_t>(); }
  void get_field(double& v) { v = get<double>(); }
  ContactHistory get_history() {
    ContactHistory h;
    for_each_history_field(h, [this](const char*, auto& field) { get_field(field); });
    if (h.tangential_stage > static_cast<std::uint32_t>(MindlinDeresiewiczStage::reloading) || h.touching > 1U) {
      throw IoError("checkpoint '" + path_ + "' holds a contact with tangential stage " +
                    std::to_string(h.tangential_stage) + " and touching flag " + std::to_string(h.touching) +
                    " (allowed 0-2 and 0-1) near byte " + std::to_string(position_) + "; the file is damaged");
    }
    return h;
  }
  std::size_t position() const { return position_; }

 private:
  const std::vector<unsigned char>& bytes_;
  std::size_t end_;
  std::size_t position_ = 0;
  std::string path_;
};

std::uint64_t fnv1a(const unsigned char* data, std::size_t size) {
  std::uint64_t hash = 14695981039346656037ULL;  // FNV-1a 64-bit offset basis (Fowler, Noll, Vo)
  for (std::size_t k = 0; k < size; ++k) {
    hash ^= data[k];
    hash *= 1099511628211ULL;
  }
  return hash;
}

}  // namespace

void Simulation::write_checkpoint(const std::string& path) const {
  Writer w;
  for (char c : magic) w.put(c);
  w.put(format_version);
  w.put(byte_order_marker);
  w.put(time_);
  w.put(dt_);
  w.put(next_id_);
  w.put(static_cast<std::uint64_t>(rebuilds_));
  w.put(removed_mass_kg_);
  w.put(static_cast<std::uint64_t>(removed_count_));
  const std::size_t n = particles_.size();
  w.put(static_cast<std::uint64_t>(n));
  for (std::size_t i = 0; i < n; ++i) {
    w.put_vec(particles_.position_m[i]);
    w.put_vec(particles_.velocity_m_s[i]);
    w.put_vec(particles_.angular_velocity_rad_s[i]);
    w.put_vec(particles_.force_n[i]);
    w.put_vec(particles_.torque_nm[i]);
    w.put(particles_.radius_m[i]);
    w.put(particles_.mass_kg[i]);
    w.put(particles_.inertia_kg_m2[i]);
    w.put(static_cast<std::int32_t>(particles_.material[i]));
    w.put(particles_.id[i]);
  }
  std::uint64_t stored = 0;
  for (std::size_t k = 0; k < pair_history_.size() && k < list_.pair_count(); ++k) {
    if (!pair_history_.empty_at(k)) ++stored;
  }
  w.put(stored);
  for (std::size_t k = 0; k < pair_history_.size() && k < list_.pair_count(); ++k) {
    if (pair_history_.empty_at(k)) continue;
    ContactHistory h = pair_history_.get(k);
    std::uint32_t a = particles_.id[list_.first()[k]], b = particles_.id[list_.second()[k]];
    if (a > b) {
      std::swap(a, b);
      h = reversed_orientation(h);
    }
    w.put(a);
    w.put(b);
    w.put_history(h);
  }
  for (std::size_t k = 0; k < n * wall_slots; ++k) {
    w.put(k < wall_slot_key_.size() ? wall_slot_key_[k] : 0U);
    w.put_history(k < wall_slot_history_.size() ? wall_slot_history_[k] : ContactHistory{});
  }
  const std::uint64_t hash = fnv1a(w.bytes().data(), w.bytes().size());
  w.put(hash);

  // Whole or not at all: unique temporary file, fsync, rename, directory fsync (auger/core/atomic_file.hpp).
  write_file_atomic(path, std::string_view(reinterpret_cast<const char*>(w.bytes().data()), w.bytes().size()));
}

void Simulation::read_checkpoint(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError("cannot open checkpoint '" + path + "'; check the path");
  const std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.size() < sizeof(magic) + sizeof(std::uint64_t)) {
    throw IoError("checkpoint '" + path + "' is too short (" + std::to_string(bytes.size()) + " bytes)");
  }
  if (std::memcmp(bytes.data(), magic, sizeof(magic)) != 0) {
    throw IoError("'" + path + "' is not an auger DEM checkpoint (wrong magic bytes)");
  }
  const std::size_t payload = bytes.size() - sizeof(std::uint64_t);
  std::uint64_t stored_hash = 0;
  std::memcpy(&stored_hash, bytes.data() + payload, sizeof(stored_hash));
  Reader r(bytes, payload, path);
  for (std::size_t k = 0; k < sizeof(magic); ++k) r.get<char>();
  const auto version = r.get<std::uint32_t>();
  if (version != format_version) {
    throw IoError("checkpoint '" + path + "' has format version " + std::to_string(version) + ", this build reads " +
                  std::to_string(format_version));
  }
  if (r.get<std::uint32_t>() != byte_order_marker) {
    throw IoError("checkpoint '" + path + "' was written on a machine with another byte order");
  }
  if (fnv1a(bytes.data(), payload) != stored_hash) {
    throw IoError("checkpoint '" + path + "' is corrupted (checksum mismatch); use an earlier checkpoint");
  }
  const double time = r.get<double>();
  const double dt = r.get<double>();
  const auto next_id = r.get<std::uint32_t>();
  const auto rebuilds = r.get<std::uint64_t>();
  const double removed_mass = r.get<double>();
  const auto removed_count = r.get<std::uint64_t>();
  const auto n = static_cast<std::size_t>(r.get<std::uint64_t>());
  // Values come from the file too: a checksum only proves the bytes are the ones written, not that a sane run
  // wrote them (fuzz_checkpoint found NaN positions, zero radii and a zero time step accepted).
  const auto damaged = [&path](const std::string& what) {
    return IoError("checkpoint '" + path + "' holds " + what + "; the file is damaged or was not written by a "
                   "healthy run (fix: restart from an earlier checkpoint or from the start)");
  };
  if (!std::isfinite(time) || time < 0.0) throw damaged("the time " + std::to_string(time) + " s");
  if (!std::isfinite(dt) || !(dt > 0.0)) throw damaged("the time step " + std::to_string(dt) + " s");
  if (!std::isfinite(removed_mass) || removed_mass < 0.0)
    throw damaged("a removed mass of " + std::to_string(removed_mass) + " kg");
  // Counts come from the file: bound them by the bytes left before reserving (a damaged count asked for exabytes
  // and threw std::length_error / bad_alloc instead of an IoError). A particle record is 18 f64 + 2 x 32 bit.
  constexpr std::size_t particle_record_bytes = 18 * sizeof(double) + 2 * sizeof(std::uint32_t);
  if (n > (payload - r.position()) / particle_record_bytes) {
    throw IoError("checkpoint '" + path + "' claims " + std::to_string(n) + " particles, more than its " +
                  std::to_string(payload - r.position()) + " remaining bytes can hold; the file is damaged");
  }
  ParticleArrays p;
  p.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 x = r.get_vec(), v = r.get_vec(), w = r.get_vec(), f = r.get_vec(), t = r.get_vec();
    const double radius = r.get<double>(), mass = r.get<double>(), inertia = r.get<double>();
    const auto material = r.get<std::int32_t>();
    const auto id = r.get<std::uint32_t>();
    const auto finite = [](const Vec3& a) { return std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z); };
    // |x| beyond 1e6 m cannot be a particle of a conveyor and overflows the cell index of the neighbour list.
    const bool position_ok = finite(x) && std::abs(x.x) < 1e6 && std::abs(x.y) < 1e6 && std::abs(x.z) < 1e6;
    if (!position_ok || !finite(v) || !finite(w) || !finite(f) || !finite(t))
      throw damaged("a non-finite or absurd position, velocity or force for particle " + std::to_string(id));
    if (!(radius > 0.0) || !std::isfinite(radius) || !(mass > 0.0) || !std::isfinite(mass) || !(inertia > 0.0) ||
        !std::isfinite(inertia))
      throw damaged("particle " + std::to_string(id) + " with radius " + std::to_string(radius) + " m, mass " +
                    std::to_string(mass) + " kg, inertia " + std::to_string(inertia) + " kg m^2 (each must be > 0)");
    if (id >= next_id) throw damaged("particle id " + std::to_string(id) + " at or above the next free id " +
                                     std::to_string(next_id));
    if (material < 0 || material >= static_cast<std::int32_t>(materials_.size())) {
      throw InputError("checkpoint '" + path + "'", "particle " + std::to_string(id) + " uses material " +
                                                        std::to_string(material) + ", but the case defines " +
                                                        std::to_string(materials_.size()),
                       "restart with the same case (materials in the same order) that wrote the checkpoint");
    }
    p.position_m.push_back(x);
    p.velocity_m_s.push_back(v);
    p.angular_velocity_rad_s.push_back(w);
    p.force_n.push_back(f);
    p.torque_nm.push_back(t);
    p.radius_m.push_back(radius);
    p.mass_kg.push_back(mass);
    p.inertia_kg_m2.push_back(inertia);
    p.material.push_back(material);
    p.id.push_back(id);
  }
  const auto pairs = r.get<std::uint64_t>();
  if (pairs > (payload - r.position()) / (2 * sizeof(std::uint32_t))) {  // each pair: two ids + its history
    throw IoError("checkpoint '" + path + "' claims " + std::to_string(pairs) + " contact pairs, more than its " +
                  std::to_string(payload - r.position()) + " remaining bytes can hold; the file is damaged");
  }
  std::vector<std::pair<std::uint64_t, ContactHistory>> histories;
  histories.reserve(pairs);
  for (std::uint64_t k = 0; k < pairs; ++k) {
    const std::uint64_t a = r.get<std::uint32_t>(), b = r.get<std::uint32_t>();
    histories.emplace_back((a << 32) | b, r.get_history());
  }
  std::vector<std::uint32_t> keys(n * wall_slots);
  std::vector<ContactHistory> slots(n * wall_slots);
  for (std::size_t k = 0; k < n * wall_slots; ++k) {
    keys[k] = r.get<std::uint32_t>();
    slots[k] = r.get_history();
  }
  if (r.position() != payload) {
    throw IoError("checkpoint '" + path + "' has " + std::to_string(payload - r.position()) +
                  " unexpected trailing bytes");
  }
  // Commit: nothing above touched the simulation.
  std::sort(histories.begin(), histories.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  particles_ = std::move(p);
  time_ = time;
  next_id_ = next_id;
  pair_history_.clear();
  list_ = NeighborList{};
  pending_histories_ = std::move(histories);
  prepare();
  if (settings_.time_step_s == 0.0 && dt != dt_) {
    // The automatic step of these particles is dt_; a stored step above it was not written by this case.
    if (dt > dt_ * 1.01) {
      throw IoError("checkpoint '" + path + "' holds the time step " + std::to_string(dt) + " s, above the stable " +
                    std::to_string(dt_) + " s of its particles (fix: restart with the case that wrote it)");
    }
    dt_ = dt;  // keep the run's step exactly
  }
  wall_slot_key_ = std::move(keys);
  wall_slot_history_ = std::move(slots);
  rebuilds_ = static_cast<std::size_t>(rebuilds);
  removed_mass_kg_ = removed_mass;
  removed_count_ = static_cast<std::size_t>(removed_count);
  rebuild(false);
  --rebuilds_;  // the restart rebuild is not one of the run's
}

}  // namespace auger::dem
