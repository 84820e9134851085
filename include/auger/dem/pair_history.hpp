#pragma once
// Contact histories of the neighbour list's pairs, stored by use: the Mindlin spring that every contact reads and
// writes each step (24 bytes), the contact state JKR and Mindlin–Deresiewicz add (16 bytes), and the fields only
// the EPSD rolling spring and Mindlin–Deresiewicz use (72 bytes, the cold part), each in its own array; the cold
// array exists only when a model needs it. A Hertz–Mindlin pass moves 24 bytes per touching pair, JKR 40 (the
// whole ContactHistory is 112).
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "auger/core/vector_growth.hpp"
#include "auger/dem/contact_model.hpp"

namespace auger::dem {

/// What JKR (touching, the contact radius as warm start) and Mindlin–Deresiewicz (a_old, the branch) add to the
/// spring.
struct PairContactState {
  double contact_radius_m = 0.0;
  std::uint32_t touching = 0;
  std::uint32_t tangential_stage = 0;
};
/// What only `rolling = epsd` and `tangential = mindlin_deresiewicz` carry.
struct PairHistoryCold {
  Vec3 rolling_spring_torque_nm;
  Vec3 turning_load_n;
  Vec3 second_turning_load_n;
};
static_assert(sizeof(PairContactState) == 16 && sizeof(PairHistoryCold) == 72, "packed without padding");

/// True when `choice` reads or writes a field of PairHistoryCold.
inline bool needs_cold_history(const ContactModelChoice& choice) noexcept {
  return choice.rolling == RollingLaw::epsd || choice.tangential == TangentialLaw::mindlin_deresiewicz;
}

/// The histories of a pair list, one entry per pair. Without the cold part (set_cold(false)) its fields read as
/// zero and writes to them are dropped: only a model that needs_cold_history uses them.
class PairHistories {
 public:
  std::size_t size() const noexcept { return spring_.size(); }
  bool has_cold() const noexcept { return has_cold_; }
  /// Adds (zero) or drops the cold part, keeping the springs and states.
  void set_cold(bool with_cold) {
    if (with_cold == has_cold_) return;
    has_cold_ = with_cold;
    if (with_cold) {
      cold_.resize(spring_.size());
    } else {
      cold_.clear();
      cold_.shrink_to_fit();
    }
  }
  /// New size; entries past the old size are empty, the others unchanged (capacity grows with headroom:
  /// auger::resize_with_headroom).
  void resize(std::size_t pairs) {
    resize_with_headroom(spring_, pairs);
    resize_with_headroom(state_, pairs);
    if (has_cold_) resize_with_headroom(cold_, pairs);
  }
  void clear() noexcept {
    spring_.clear();
    state_.clear();
    cold_.clear();
  }
  void swap(PairHistories& other) noexcept {
    spring_.swap(other.spring_);
    state_.swap(other.state_);
    cold_.swap(other.cold_);
    std::swap(has_cold_, other.has_cold_);
  }

  /// The whole history of pair k (cold fields zero without the cold part).
  ContactHistory get(std::size_t k) const noexcept {
    ContactHistory h;
    const PairContactState& state = state_[k];
    h.tangential_spring_m = spring_[k];
    h.contact_radius_m = state.contact_radius_m;
    h.touching = state.touching;
    h.tangential_stage = state.tangential_stage;
    if (has_cold_) {
      const PairHistoryCold& cold = cold_[k];
      h.rolling_spring_torque_nm = cold.rolling_spring_torque_nm;
      h.turning_load_n = cold.turning_load_n;
      h.second_turning_load_n = cold.second_turning_load_n;
    }
    return h;
  }
  void set(std::size_t k, const ContactHistory& h) noexcept {
    PairContactState& state = state_[k];
    spring_[k] = h.tangential_spring_m;
    state.contact_radius_m = h.contact_radius_m;
    state.touching = h.touching;
    state.tangential_stage = h.tangential_stage;
    if (has_cold_) {
      PairHistoryCold& cold = cold_[k];
      cold.rolling_spring_torque_nm = h.rolling_spring_torque_nm;
      cold.turning_load_n = h.turning_load_n;
      cold.second_turning_load_n = h.second_turning_load_n;
    }
  }
  /// history_is_empty(get(k)), reading only what is stored.
  bool empty_at(std::size_t k) const noexcept {
    const PairContactState& state = state_[k];
    if (state.touching != 0 || state.tangential_stage != 0 || norm2(spring_[k]) != 0.0) return false;
    if (!has_cold_) return true;
    const PairHistoryCold& cold = cold_[k];
    return norm2(cold.rolling_spring_torque_nm) == 0.0 && norm2(cold.turning_load_n) == 0.0 &&
           norm2(cold.second_turning_load_n) == 0.0;
  }
  void reset(std::size_t k) noexcept {
    spring_[k] = Vec3{};
    state_[k] = PairContactState{};
    if (has_cold_) cold_[k] = PairHistoryCold{};
  }
  /// Entry k := entry q of `from` (cold fields zero where `from` has none).
  void copy(std::size_t k, const PairHistories& from, std::size_t q) noexcept {
    spring_[k] = from.spring_[q];
    state_[k] = from.state_[q];
    if (has_cold_) cold_[k] = from.has_cold_ ? from.cold_[q] : PairHistoryCold{};
  }
  /// Every entry empty.
  void reset_all() {
    std::fill(spring_.begin(), spring_.end(), Vec3{});
    std::fill(state_.begin(), state_.end(), PairContactState{});
    std::fill(cold_.begin(), cold_.end(), PairHistoryCold{});
  }
  /// The springs and the contact states, for the batch kernels' gather and scatter.
  Vec3* springs() noexcept { return spring_.data(); }
  PairContactState* states() noexcept { return state_.data(); }
  /// The cold parts (null without them), for the batch kernels' EPSD rolling spring.
  PairHistoryCold* colds() noexcept { return has_cold_ ? cold_.data() : nullptr; }

 private:
  std::vector<Vec3> spring_;
  std::vector<PairContactState> state_;
  std::vector<PairHistoryCold> cold_;  // empty unless has_cold_
  bool has_cold_ = false;
};

}  // namespace auger::dem
