#pragma once
// Registry of the contact law's sub-models.  The law has five slots,
// evaluated in a fixed order (normal -> damping -> tangential -> rolling,
// then the wear booked from the resulting forces); each slot holds one part.
// contact_parts() is the one table of the parts: slot, name, the enum value
// the part selects, the parameters it reads and what it computes.  Parsing
// (ContactModel::from_slots), printing (describe) and validation go
// through it.  The hot loops dispatch on the enum values (evaluate_contact
// here, the wear records in wall_contacts.cpp), resolved once from the
// names.  A new part is one struct in parts.hpp (or wear.hpp), one enum
// value, one table row in registry.cpp, its branch in evaluate_contact and
// one test.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "dem/contact/parts.hpp"

namespace bionicwear::dem {

/// The slots of the contact law, in the order of evaluation.
enum class ContactSlot : uint8_t { Normal, Damping, Tangential, Rolling, Wear };
constexpr int kContactSlots = 5;
/// The slot's key in a scenario's [contact] table ("normal", ..., "wear").
const char* slot_name(ContactSlot s);

enum class NormalPart : uint8_t { Hertz };
enum class DampingPart : uint8_t { HertzRestitution, None };
enum class TangentialPart : uint8_t { MindlinNoSlip, None };
enum class RollingPart : uint8_t { ConstantDirectional, None };
/// What is booked per wall triangle (wear.hpp): the Archard volume, the
/// impact energies, or both.  Forces, impulses and contact counts are
/// booked in any case.
enum class WearPart : uint8_t { ArchardAndImpactEnergy, Archard, ImpactEnergy };

/// One row of the registry: a part of one slot.
struct PartInfo {
  ContactSlot slot;
  const char* name;
  uint8_t code;          ///< the part's enum value in its slot (NormalPart, DampingPart, ...)
  const char* reads;     ///< the parameters it reads and where they come from
  const char* computes;  ///< what it computes
};
/// Every registered part, in slot order.
const std::vector<PartInfo>& contact_parts();

struct ContactModel {
  NormalPart normal = NormalPart::Hertz;
  DampingPart damping = DampingPart::HertzRestitution;
  TangentialPart tangential = TangentialPart::MindlinNoSlip;
  RollingPart rolling = RollingPart::ConstantDirectional;
  WearPart wear = WearPart::ArchardAndImpactEnergy;
  /// If true the total normal force is clamped at >= 0 (no attraction at
  /// the end of a damped contact).  Default false, as EDEM/LIGGGHTS.
  bool clamp_attraction = false;

  /// Part names, one per slot (index: ContactSlot).
  using SlotNames = std::array<std::string, kContactSlots>;
  /// Builds a model from one part name per slot; throws InputError naming
  /// `key`.slot and listing the known names on an unknown one.
  static ContactModel from_slots(const SlotNames& names, const std::string& key = "contact_model");
  /// As from_slots, with the default wear part.
  static ContactModel from_names(const std::string& normal, const std::string& damping,
                                 const std::string& tangential, const std::string& rolling,
                                 const std::string& key = "contact_model");
  /// The enum value of slot s, and setting it.
  uint8_t part(ContactSlot s) const;
  void set_part(ContactSlot s, uint8_t code);
  /// The registry row of slot s's part; throws std::logic_error when the
  /// slot holds a value that no row registers.
  const PartInfo& info(ContactSlot s) const;
  /// Throws std::logic_error when a slot holds an unregistered value.
  void validate() const;
  /// "normal=hertz damping=... tangential=... rolling=... wear=..." (and " clamp_attraction").
  std::string describe() const;
  /// Whether the force parts are the default law (Hertz, restitution
  /// damping, Mindlin, constant directional rolling, no clamp): the one the
  /// pair loop evaluates two pairs at a time (dem/core/pair_law_x2.hpp).
  bool is_default_law() const {
    return normal == NormalPart::Hertz && damping == DampingPart::HertzRestitution &&
           tangential == TangentialPart::MindlinNoSlip && rolling == RollingPart::ConstantDirectional &&
           !clamp_attraction;
  }
  /// Whether the wear part books the Archard volume / the impact energies.
  bool books_archard() const { return wear != WearPart::ImpactEnergy; }
  bool books_impact_energy() const { return wear != WearPart::Archard; }
};

/// Result of one contact evaluation (forces on particle i).
struct ContactForce {
  Vec3 force;        ///< total force on i [N]
  Vec3 ft;           ///< tangential part [N]
  double fn = 0;     ///< normal force magnitude (signed, > 0 repulsive) [N]
  Vec3 roll_torque;  ///< rolling-friction torque on i [N m]
  bool sliding = false;
};

/// Evaluates the composed model.  `xi` is the pair's tangential history.
inline ContactForce evaluate_contact(const ContactModel& m, const ContactGeometry& g,
                                     const ContactCoeffs& c, Vec3& xi, double dt) {
  ContactForce r;
  const NormalHertz::Result nr = NormalHertz::eval(g, c);
  const double vn = dot(g.v_rel, g.n);
  double fn = nr.force;
  double damp = 0;
  if (m.damping == DampingPart::HertzRestitution) {
    damp = c.damp_factor;
    fn -= DampingHertz::coefficient(nr.stiffness, g, c) * vn;
  }
  if (m.clamp_attraction && fn < 0) fn = 0;
  r.fn = fn;
  if (m.tangential == TangentialPart::MindlinNoSlip) {
    r.ft = TangentialMindlin::eval(xi, g, c, fn, damp, dt, &r.sliding);
  }
  r.force = g.n * fn + r.ft;
  if (m.rolling == RollingPart::ConstantDirectional) r.roll_torque = RollingConstantDirectional::eval(g, c, fn, dt);
  return r;
}

}  // namespace bionicwear::dem
