#pragma once
// Registry of contact-law parts: a name per part and slot, and the
// composed ContactModel evaluated in a fixed order.  A new part is one
// struct in parts.hpp, one row in registry.cpp and one test.
#include <string>
#include <vector>

#include "dem/contact/parts.hpp"

namespace bionicwear::dem {

enum class NormalPart { Hertz };
enum class DampingPart { HertzRestitution, None };
enum class TangentialPart { MindlinNoSlip, None };
enum class RollingPart { ConstantDirectional, None };

struct PartInfo {
  std::string slot, name, description;
};
/// All registered parts, for documentation and error messages.
const std::vector<PartInfo>& contact_parts();

struct ContactModel {
  NormalPart normal = NormalPart::Hertz;
  DampingPart damping = DampingPart::HertzRestitution;
  TangentialPart tangential = TangentialPart::MindlinNoSlip;
  RollingPart rolling = RollingPart::ConstantDirectional;
  /// If true the total normal force is clamped at >= 0 (no attraction at
  /// the end of a damped contact).  Default false, as EDEM/LIGGGHTS.
  bool clamp_attraction = false;

  /// Builds a model from part names; throws InputError naming `key` and
  /// listing the known names on an unknown one.
  static ContactModel from_names(const std::string& normal, const std::string& damping,
                                 const std::string& tangential, const std::string& rolling,
                                 const std::string& key = "contact_model");
  std::string describe() const;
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
