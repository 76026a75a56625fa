// Contact-law registry: the table covers every part once, names round-trip
// through parsing and printing, and the wear slot books what it names.
#include <gtest/gtest.h>

#include <numeric>
#include <set>
#include <string>
#include <utility>

#include "dem/contact/registry.hpp"
#include "dem/core/system.hpp"
#include "dem/walls/primitives.hpp"
#include "util/error.hpp"

using namespace bionicwear::dem;

TEST(Registry, EveryRowRoundTripsThroughParsingAndPrinting) {
  std::set<std::pair<int, std::string>> names;
  std::set<std::pair<int, int>> codes;
  for (const PartInfo& p : contact_parts()) {
    EXPECT_TRUE(names.insert({static_cast<int>(p.slot), p.name}).second) << p.name << " twice in its slot";
    EXPECT_TRUE(codes.insert({static_cast<int>(p.slot), p.code}).second) << p.name << ": code registered twice";
    EXPECT_FALSE(std::string(p.reads).empty());
    EXPECT_FALSE(std::string(p.computes).empty());
    const ContactModel def;
    ContactModel::SlotNames n;
    for (int k = 0; k < kContactSlots; ++k)
      n[static_cast<size_t>(k)] = def.info(static_cast<ContactSlot>(k)).name;
    n[static_cast<size_t>(p.slot)] = p.name;
    const ContactModel m = ContactModel::from_slots(n);
    EXPECT_EQ(m.part(p.slot), p.code);
    EXPECT_NE(m.describe().find(std::string(slot_name(p.slot)) + "=" + p.name), std::string::npos) << m.describe();
  }
  // every slot has at least one part, and the defaults are registered
  for (int k = 0; k < kContactSlots; ++k) {
    bool any = false;
    for (const PartInfo& p : contact_parts()) any |= static_cast<int>(p.slot) == k;
    EXPECT_TRUE(any) << slot_name(static_cast<ContactSlot>(k));
  }
  EXPECT_NO_THROW(ContactModel{}.validate());
  EXPECT_EQ(ContactModel{}.describe(),
            "normal=hertz damping=hertz_restitution tangential=mindlin_no_slip rolling=constant_directional "
            "wear=archard_and_impact_energy");
}

TEST(Registry, UnknownNameListsTheSlotsParts) {
  ContactModel::SlotNames n{"hertz", "none", "none", "none", "erosion"};
  try {
    (void)ContactModel::from_slots(n, "contact");
    FAIL() << "no throw";
  } catch (const bionicwear::InputError& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("contact.wear"), std::string::npos) << w;
    EXPECT_NE(w.find("archard, impact_energy"), std::string::npos) << w;
  }
}

namespace {
/// A sphere pressed on a plane sliding under it for 2000 steps with wear part `wear`.
TriangleWear slide(WearPart wear) {
  MaterialTable t;
  const int a = t.add({"ore", 4850, 65e9, 0.24});
  Material s{"steel", 7932, 78e9, 0.30};
  s.archard_alpha_m2_n = 1e-12;
  const int b = t.add(s);
  t.set_pair(a, a, {0.4, 0.5, 0});
  t.set_pair(a, b, {0.4, 0.5, 0});
  t.set_pair(b, b, {0.4, 0.5, 0});
  SimParams sp;
  sp.model.wear = wear;
  System sys(t, sp);
  WallMotion mo;
  mo.velocity_m_s = {-0.2, 0, 0};
  sys.add_wall(Wall("plane", make_plane({-0.002, -0.002, 0}, {0.006, 0, 0}, {0, 0.006, 0}, 1e-3), 1, mo));
  ParticleInit p;
  p.radius = 2e-3;
  p.flags = kNoRotation | kLockX | kLockY;
  p.body_force = {0, 0, -5.0};
  p.position = {0, 0, 2e-3 - 9.1e-7};
  sys.add_particle(p);
  sys.run_steps(2000);
  return sys.walls()[0].wear;
}
double sum(const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0); }
}  // namespace

TEST(Registry, WearSlotBooksWhatItNames) {
  const TriangleWear both = slide(WearPart::ArchardAndImpactEnergy);
  const TriangleWear arch = slide(WearPart::Archard);
  const TriangleWear imp = slide(WearPart::ImpactEnergy);
  EXPECT_GT(sum(both.archard_m3), 0.0);
  EXPECT_GT(sum(both.cutting_j), 0.0);
  EXPECT_EQ(arch.archard_m3, both.archard_m3);
  EXPECT_EQ(sum(arch.cutting_j) + sum(arch.deformation_j), 0.0);
  EXPECT_EQ(imp.cutting_j, both.cutting_j);
  EXPECT_EQ(imp.deformation_j, both.deformation_j);
  EXPECT_EQ(sum(imp.archard_m3), 0.0);
  // forces, impulses and contact counts do not depend on the wear part
  EXPECT_EQ(arch.impulse_n_ns, both.impulse_n_ns);
  EXPECT_EQ(imp.contacts, both.contacts);
}
