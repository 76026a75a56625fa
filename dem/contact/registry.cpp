#include "dem/contact/registry.hpp"
#include "dem/wear/wear.hpp"

#include <stdexcept>

#include <fmt/format.h>

#include "util/error.hpp"

namespace bionicwear::dem {

namespace {
constexpr std::array<ContactSlot, kContactSlots> kSlots = {ContactSlot::Normal, ContactSlot::Damping,
                                                           ContactSlot::Tangential, ContactSlot::Rolling,
                                                           ContactSlot::Wear};
template <class E>
constexpr uint8_t code(E e) {
  return static_cast<uint8_t>(e);
}
}  // namespace

const char* slot_name(ContactSlot s) {
  switch (s) {
    case ContactSlot::Normal: return "normal";
    case ContactSlot::Damping: return "damping";
    case ContactSlot::Tangential: return "tangential";
    case ContactSlot::Rolling: return "rolling";
    case ContactSlot::Wear: return "wear";
  }
  return "?";
}

// The table.  "reads": the per-pair coefficients come from MaterialTable
// (material.hpp: E*, G* from the shear moduli and Poisson ratios, the
// damping factor from the restitution, mu_s, mu_r from the pair table),
// computed once per material pair; the geometry (r*, m*, overlap, relative
// velocities) from the contact.
const std::vector<PartInfo>& contact_parts() {
  static const std::vector<PartInfo> parts = {
      {ContactSlot::Normal, NormalHertz::name, code(NormalPart::Hertz), "E* of the pair; r*, overlap",
       "Hertz, F = 4/3 E* sqrt(r*) delta^1.5 (Eq. 5.4, Table 5.1)"},
      {ContactSlot::Damping, DampingHertz::name, code(DampingPart::HertzRestitution),
       "restitution e of the pair; normal stiffness, m*",
       "viscous, D = 2 sqrt(5/6) |beta(e)| sqrt(S m*) (Table 5.1)"},
      {ContactSlot::Damping, "none", code(DampingPart::None), "nothing", "no damping (elastic)"},
      {ContactSlot::Tangential, TangentialMindlin::name, code(TangentialPart::MindlinNoSlip),
       "G* and friction mu_s of the pair; r*, overlap, tangential history",
       "Mindlin spring S_t = 8 G* sqrt(r* delta) with history, Coulomb cap (Eq. 5.5)"},
      {ContactSlot::Tangential, TangentialNone::name, code(TangentialPart::None), "nothing", "frictionless"},
      {ContactSlot::Rolling, RollingConstantDirectional::name, code(RollingPart::ConstantDirectional),
       "rolling friction mu_r of the pair; F_n, r*, I*, relative spin",
       "EDEM constant directional torque |M| = mu_r F_n r*"},
      {ContactSlot::Rolling, "none", code(RollingPart::None), "nothing", "no rolling friction"},
      {ContactSlot::Wear, "archard_and_impact_energy", code(WearPart::ArchardAndImpactEnergy),
       "wall material: archard_alpha (eps_cutting, eps_deformation after the run)",
       "both laws below, booked per triangle"},
      {ContactSlot::Wear, ArchardWear::name, code(WearPart::Archard), "wall material: archard_alpha",
       "Archard sliding wear dW = alpha F_n |v_t| dt (Eq. 5.6-5.7); no impact energies"},
      {ContactSlot::Wear, ImpactEnergyWear::name, code(WearPart::ImpactEnergy),
       "wall material: eps_cutting, eps_deformation (after the run)",
       "cutting/deformation energy, W = E_c/eps_c + E_d/eps_d (Eq. 5.18-5.19); no Archard volume"},
  };
  return parts;
}

namespace {
const PartInfo* find_part(ContactSlot s, uint8_t c) {
  for (const auto& p : contact_parts())
    if (p.slot == s && p.code == c) return &p;
  return nullptr;
}

[[noreturn]] void unknown(const std::string& key, ContactSlot s, const std::string& v) {
  std::string names;
  for (const auto& p : contact_parts())
    if (p.slot == s) names += (names.empty() ? "" : ", ") + std::string(p.name);
  throw bad_value(key + "." + slot_name(s), v, "unknown part; known: " + names);
}
}  // namespace

uint8_t ContactModel::part(ContactSlot s) const {
  switch (s) {
    case ContactSlot::Normal: return code(normal);
    case ContactSlot::Damping: return code(damping);
    case ContactSlot::Tangential: return code(tangential);
    case ContactSlot::Rolling: return code(rolling);
    case ContactSlot::Wear: return code(wear);
  }
  return 0;
}

void ContactModel::set_part(ContactSlot s, uint8_t c) {
  switch (s) {
    case ContactSlot::Normal: normal = static_cast<NormalPart>(c); break;
    case ContactSlot::Damping: damping = static_cast<DampingPart>(c); break;
    case ContactSlot::Tangential: tangential = static_cast<TangentialPart>(c); break;
    case ContactSlot::Rolling: rolling = static_cast<RollingPart>(c); break;
    case ContactSlot::Wear: wear = static_cast<WearPart>(c); break;
  }
}

const PartInfo& ContactModel::info(ContactSlot s) const {
  const PartInfo* p = find_part(s, part(s));
  if (!p) throw std::logic_error(fmt::format("contact model: slot {} holds unregistered part {}", slot_name(s), part(s)));
  return *p;
}

void ContactModel::validate() const {
  for (ContactSlot s : kSlots) (void)info(s);
}

ContactModel ContactModel::from_slots(const SlotNames& names, const std::string& key) {
  ContactModel m;
  for (ContactSlot s : kSlots) {
    const std::string& v = names[static_cast<size_t>(s)];
    const PartInfo* hit = nullptr;
    for (const auto& p : contact_parts())
      if (p.slot == s && v == p.name) hit = &p;
    if (!hit) unknown(key, s, v);
    m.set_part(s, hit->code);
  }
  m.validate();
  return m;
}

ContactModel ContactModel::from_names(const std::string& normal, const std::string& damping,
                                      const std::string& tangential, const std::string& rolling,
                                      const std::string& key) {
  return from_slots({normal, damping, tangential, rolling, ContactModel{}.info(ContactSlot::Wear).name}, key);
}

std::string ContactModel::describe() const {
  std::string out;
  for (ContactSlot s : kSlots) out += fmt::format("{}{}={}", out.empty() ? "" : " ", slot_name(s), info(s).name);
  if (clamp_attraction) out += " clamp_attraction";
  return out;
}

}  // namespace bionicwear::dem
