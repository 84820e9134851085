#pragma once
// The registry of contact laws: for every slot of a contact model (normal, tangential, rolling, damping,
// friction cap, JKR break-off) the table of its laws, one row per law (card name, enum value, what it is). The
// card schema's choices and the parsing of a card's law names come from these tables, so a law is selectable
// exactly when it has a row; an unknown name is an InputError with a did-you-mean. See docs/dem.md, "Contact
// kernels and the law registry".
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "auger/dem/contact_laws.hpp"
#include "auger/dem/contact_model.hpp"

namespace auger::dem::contact {

/// One row of a slot's table.
template <class Law>
struct LawEntry {
  std::string_view name;  ///< the card's name of the law
  Law law;
  std::string_view description;
};

/// The slot tables (the first row of each is the slot's default; ContactModelChoice{} holds the same).
std::span<const LawEntry<NormalLaw>> normal_laws() noexcept;
std::span<const LawEntry<TangentialLaw>> tangential_laws() noexcept;
std::span<const LawEntry<RollingLaw>> rolling_laws() noexcept;
std::span<const LawEntry<DampingLaw>> damping_laws() noexcept;
std::span<const LawEntry<FrictionCap>> friction_caps() noexcept;
std::span<const LawEntry<JkrBreakOff>> break_off_rules() noexcept;

/// The table of a slot by its enum type (normal_laws() for NormalLaw, ...).
template <class Law>
std::span<const LawEntry<Law>> law_table() noexcept;
template <>
inline std::span<const LawEntry<NormalLaw>> law_table<NormalLaw>() noexcept {
  return normal_laws();
}
template <>
inline std::span<const LawEntry<TangentialLaw>> law_table<TangentialLaw>() noexcept {
  return tangential_laws();
}
template <>
inline std::span<const LawEntry<RollingLaw>> law_table<RollingLaw>() noexcept {
  return rolling_laws();
}
template <>
inline std::span<const LawEntry<DampingLaw>> law_table<DampingLaw>() noexcept {
  return damping_laws();
}
template <>
inline std::span<const LawEntry<FrictionCap>> law_table<FrictionCap>() noexcept {
  return friction_caps();
}
template <>
inline std::span<const LawEntry<JkrBreakOff>> law_table<JkrBreakOff>() noexcept {
  return break_off_rules();
}

/// The names of a slot's laws in table order (a card schema's choices).
template <class Law>
std::vector<std::string> law_names() {
  std::vector<std::string> names;
  for (const LawEntry<Law>& entry : law_table<Law>()) names.emplace_back(entry.name);
  return names;
}

/// The card name of `law`.
template <class Law>
std::string_view law_name(Law law) noexcept {
  for (const LawEntry<Law>& entry : law_table<Law>()) {
    if (entry.law == law) return entry.name;
  }
  return {};
}

/// Throws InputError(where, unknown law, did-you-mean and the choices).
[[noreturn]] void throw_unknown_law(std::string_view where, std::string_view name,
                                    const std::vector<std::string>& choices);

/// The law of a slot called `name`; InputError naming `where` (e.g. "material card: model.rolling") with a
/// did-you-mean and the slot's choices when no row has that name.
template <class Law>
Law law_from_name(std::string_view name, std::string_view where) {
  for (const LawEntry<Law>& entry : law_table<Law>()) {
    if (entry.name == name) return entry.law;
  }
  throw_unknown_law(where, name, law_names<Law>());
}

}  // namespace auger::dem::contact
