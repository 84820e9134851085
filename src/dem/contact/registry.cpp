// The contact-law tables (contact/registry.hpp): one row per law. A law added to the engine gets its kernel in
// contact/kernels.hpp, its enum value and one row here.
#include "auger/dem/contact/registry.hpp"

#include <array>
#include <string>

#include "auger/core/error.hpp"
#include "auger/core/math.hpp"

namespace auger::dem::contact {
namespace {

constexpr std::array<LawEntry<NormalLaw>, 2> kNormal{{
    {"hertz", NormalLaw::hertz, "Hertz, F = (4/3)E* sqrt(R*) delta^(3/2)"},
    {"jkr", NormalLaw::jkr, "JKR (Johnson, Kendall & Roberts 1971): Hertz with surface energy, kept to break-off"},
}};
constexpr std::array<LawEntry<TangentialLaw>, 3> kTangential{{
    {"mindlin", TangentialLaw::mindlin, "no-slip 8G*a spring with the Coulomb cap (the fast default)"},
    {"none", TangentialLaw::none, "no tangential force"},
    {"mindlin_deresiewicz", TangentialLaw::mindlin_deresiewicz,
     "partial slip with loading history (Mindlin & Deresiewicz 1953; ~1.9x the step cost)"},
}};
constexpr std::array<LawEntry<RollingLaw>, 4> kRolling{{
    {"none", RollingLaw::none, "no rolling resistance"},
    {"constant_torque", RollingLaw::constant_torque,
     "model A of Ai et al. 2011: -mu_r R* F_cap along the relative rolling"},
    {"epsd", RollingLaw::epsd, "model C of Ai et al. 2011: elastic-plastic spring-dashpot"},
    {"own_spin", RollingLaw::own_spin, "EDEM's standard: -mu_r F_cap R_k along each particle's own spin"},
}};
constexpr std::array<LawEntry<DampingLaw>, 3> kDamping{{
    {"restitution_elastic", DampingLaw::restitution_elastic, "restitution damping on the stiffness 2E*a (default)"},
    {"none", DampingLaw::none, "no viscous damping"},
    {"restitution_overlap", DampingLaw::restitution_overlap, "restitution damping on 2E*sqrt(R* delta) (not with JKR)"},
}};
constexpr std::array<LawEntry<FrictionCap>, 2> kFrictionCap{{
    {"thornton_offset", FrictionCap::thornton_offset, "mu (F_n + 2F_c), Thornton 1991 (default)"},
    {"repulsive_part", FrictionCap::repulsive_part, "mu 4E*a^3/(3R*), as EDEM documents"},
}};
constexpr std::array<LawEntry<JkrBreakOff>, 3> kBreakOff{{
    {"displacement_controlled", JkrBreakOff::displacement_controlled,
     "at the turning point of delta(a), Thornton & Ning 1998 (default)"},
    {"load_controlled", JkrBreakOff::load_controlled, "at the force minimum -3 pi gamma R*"},
    {"edem", JkrBreakOff::edem, "at EDEM's documented break-off radius"},
}};

}  // namespace

std::span<const LawEntry<NormalLaw>> normal_laws() noexcept { return kNormal; }
std::span<const LawEntry<TangentialLaw>> tangential_laws() noexcept { return kTangential; }
std::span<const LawEntry<RollingLaw>> rolling_laws() noexcept { return kRolling; }
std::span<const LawEntry<DampingLaw>> damping_laws() noexcept { return kDamping; }
std::span<const LawEntry<FrictionCap>> friction_caps() noexcept { return kFrictionCap; }
std::span<const LawEntry<JkrBreakOff>> break_off_rules() noexcept { return kBreakOff; }

void throw_unknown_law(std::string_view where, std::string_view name, const std::vector<std::string>& choices) {
  std::string list;
  for (const std::string& choice : choices) list += (list.empty() ? "" : ", ") + choice;
  const std::string near = closest_match(name, choices);
  throw InputError(std::string(where), "unknown contact law '" + std::string(name) + "'",
                   (near.empty() ? std::string() : "did you mean '" + near + "'? ") + "choose one of: " + list);
}

}  // namespace auger::dem::contact
