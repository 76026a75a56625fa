#include "dem/contact/registry.hpp"
#include "dem/wear/wear.hpp"

#include <fmt/format.h>

#include "util/error.hpp"

namespace bionicwear::dem {

const std::vector<PartInfo>& contact_parts() {
  static const std::vector<PartInfo> parts = {
      {"normal", NormalHertz::name, "Hertz, F = 4/3 E* sqrt(r*) delta^1.5 (Eq. 5.4, Table 5.1)"},
      {"damping", DampingHertz::name, "viscous, D = 2 sqrt(5/6) |beta(e)| sqrt(S m*) (Table 5.1)"},
      {"damping", "none", "no damping (elastic)"},
      {"tangential", TangentialMindlin::name, "Mindlin spring S_t = 8 G* sqrt(r* delta) with history, Coulomb cap (Eq. 5.5)"},
      {"tangential", TangentialNone::name, "frictionless"},
      {"rolling", RollingConstantDirectional::name, "EDEM constant directional torque |M| = mu_r F_n r*"},
      {"rolling", "none", "no rolling friction"},
      {"wear", ArchardWear::name, "Archard sliding wear dW = alpha F_n |v_t| dt (Eq. 5.6-5.7)"},
      {"wear", ImpactEnergyWear::name, "cutting/deformation energy, W = E_c/eps_c + E_d/eps_d (Eq. 5.18-5.19)"},
  };
  return parts;
}

namespace {
[[noreturn]] void unknown(const std::string& key, const std::string& slot, const std::string& v) {
  std::string names;
  for (const auto& p : contact_parts())
    if (p.slot == slot) names += (names.empty() ? "" : ", ") + p.name;
  throw bad_value(key + "." + slot, v, "unknown part; known: " + names);
}
}  // namespace

ContactModel ContactModel::from_names(const std::string& normal, const std::string& damping,
                                      const std::string& tangential, const std::string& rolling,
                                      const std::string& key) {
  ContactModel m;
  if (normal == NormalHertz::name) m.normal = NormalPart::Hertz;
  else unknown(key, "normal", normal);
  if (damping == DampingHertz::name) m.damping = DampingPart::HertzRestitution;
  else if (damping == "none") m.damping = DampingPart::None;
  else unknown(key, "damping", damping);
  if (tangential == TangentialMindlin::name) m.tangential = TangentialPart::MindlinNoSlip;
  else if (tangential == TangentialNone::name) m.tangential = TangentialPart::None;
  else unknown(key, "tangential", tangential);
  if (rolling == RollingConstantDirectional::name) m.rolling = RollingPart::ConstantDirectional;
  else if (rolling == "none") m.rolling = RollingPart::None;
  else unknown(key, "rolling", rolling);
  return m;
}

std::string ContactModel::describe() const {
  return fmt::format("normal={} damping={} tangential={} rolling={}{}", NormalHertz::name,
                     damping == DampingPart::None ? "none" : DampingHertz::name,
                     tangential == TangentialPart::None ? "none" : TangentialMindlin::name,
                     rolling == RollingPart::None ? "none" : RollingConstantDirectional::name,
                     clamp_attraction ? " clamp_attraction" : "");
}

}  // namespace bionicwear::dem
