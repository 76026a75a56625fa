// Single-particle verification cases (thesis ch. 5, SPEC S1/S2) against the
// thesis, analytic values and an independent fine-step integration.
#include <gtest/gtest.h>

#include <cmath>

#include "dem/cases/verify.hpp"
#include "dem/contact/material.hpp"
#include "dem/contact/timestep.hpp"

using namespace bionicwear::dem;

namespace {
double pod_ratio(const CaseParams& p) {
  const PinOnDiskResult r = run_pin_on_disk(p);
  return r.wear_per_revolution_m3 / r.expected_per_revolution_m3;
}
}  // namespace

TEST(PinOnDisk, ReferenceCaseMatchesArchardWithin1Percent) {
  const PinOnDiskResult r = run_pin_on_disk(pin_on_disk_defaults());
  EXPECT_NEAR(r.expected_per_revolution_m3, 4.50e-12, 0.01e-12);  // alpha F l of Table 5.9
  EXPECT_NEAR(r.wear_per_revolution_m3 / r.expected_per_revolution_m3, 1.0, 0.01);
  const double m = 4850 * 4.0 / 3.0 * M_PI * 8e-9;
  EXPECT_NEAR(r.normal_force_n, 5.0 + m * 9.81, 1e-3);
}

TEST(PinOnDisk, LinearInForce) {
  double per_newton[3];
  int k = 0;
  for (double f : {3.0, 5.0, 9.0}) {
    CaseParams p = pin_on_disk_defaults();
    p.force_n = f;
    const PinOnDiskResult r = run_pin_on_disk(p);
    EXPECT_NEAR(r.wear_per_revolution_m3 / r.expected_per_revolution_m3, 1.0, 0.01) << "F = " << f;
    per_newton[k++] = r.wear_per_revolution_m3 / r.normal_force_n;
  }
  EXPECT_NEAR(per_newton[0] / per_newton[2], 1.0, 0.01);
}

TEST(PinOnDisk, InsensitiveToMaterialSpeedRestitution) {
  struct V { const char* key; double value; };
  for (V v : {V{"poisson", 0.26}, V{"shear_modulus_Pa", 75e9}, V{"velocity_m_s", 0.3},
              V{"restitution", 0.5}, V{"friction", 0.5}}) {
    CaseParams p = pin_on_disk_defaults();
    p.apply({{v.key, std::to_string(v.value)}});
    EXPECT_NEAR(pod_ratio(p), 1.0, 0.01) << v.key << " = " << v.value;
  }
}

TEST(PinOnDisk, InsensitiveToMeshSizeAndTimeStep) {
  for (double h : {0.55e-3, 2.2e-3, 4.4e-3}) {
    CaseParams p = pin_on_disk_defaults();
    p.mesh_size_m = h;
    p.duration_s = 0.01;
    EXPECT_NEAR(pod_ratio(p), 1.0, 0.01) << "mesh " << h;
  }
  const double tr = rayleigh_step(2e-3, 4850, 65e9, 0.24);
  for (double frac : {0.5, 1.3, 1.87}) {
    CaseParams p = pin_on_disk_defaults();
    p.dt_s = frac * tr;
    EXPECT_NEAR(pod_ratio(p), 1.0, 0.01) << "dt = " << frac << " t_R";
  }
}

// --- S2 impact -------------------------------------------------------------

namespace {
// Independent reference: sphere on a rigid flat wall in the x-z plane with
// spin about y, semi-implicit Euler at a tiny step, the same contact law
// (Hertz + restitution damping, Mindlin spring with Coulomb cap).
struct RefImpact {
  double ec = 0, ed = 0, tc = 0, e = 0;
};
RefImpact reference_impact(double angle_deg, double dt) {
  const double R = 2e-3, rho = 4850, v0 = 3.0, mu = 0.6, e_in = 0.4;
  const double m = rho * 4.0 / 3.0 * M_PI * R * R * R, I = 0.4 * m * R * R;
  const double E1 = 2 * 65e9 * 1.24, E2 = 2 * 78e9 * 1.30;
  const double es = 1.0 / ((1 - 0.24 * 0.24) / E1 + (1 - 0.09) / E2);
  const double gs = 1.0 / ((2 - 0.24) / 65e9 + (2 - 0.30) / 78e9);
  const double le = std::log(e_in), beta = -le / std::sqrt(le * le + M_PI * M_PI);
  const double b = angle_deg * M_PI / 180;
  double z = R, vx = v0 * std::cos(b), vz = -v0 * std::sin(b), w = 0, xi = 0;
  RefImpact out;
  bool started = false;
  for (long k = 0; k < 100000000; ++k) {
    const double d = R - z;
    double fn = 0, ft = 0, vt = 0, vn = 0;
    if (d > 0) {
      started = true;
      const double a = R - 0.5 * d;
      const double sn = 2 * es * std::sqrt(R * d), st = 8 * gs * std::sqrt(R * d);
      vn = vz;
      vt = vx - w * a;
      fn = 2.0 / 3.0 * sn * d - 2 * std::sqrt(5.0 / 6.0) * beta * std::sqrt(sn * m) * vn;
      xi += vt * dt;
      const double cap = mu * std::max(fn, 0.0);
      double fs = -st * xi;
      if (std::fabs(fs) > cap) {
        fs = std::copysign(cap, fs);
        xi = -fs / st;
      }
      ft = fs - 2 * std::sqrt(5.0 / 6.0) * beta * std::sqrt(st * m) * vt;
      if (std::fabs(ft) > cap) ft = std::copysign(cap, ft);
      out.ec += std::fabs(ft * vt) * dt;
      out.ed += std::fabs(fn * vn) * dt;
      out.tc += dt;
      vx += ft / m * dt;
      vz += fn / m * dt;
      w += -a * ft / I * dt;
    } else if (started) {
      break;
    }
    z += vz * dt;
  }
  out.e = vz / (v0 * std::sin(b));
  return out;
}
}  // namespace

TEST(Impact, ReferenceCaseAgainstThesis) {
  const ImpactResult r = run_impact(impact_defaults());  // dt = 1e-6 s as Table 5.12
  EXPECT_NEAR(r.cutting_energy_j / 0.21e-3, 1.0, 0.20);
  EXPECT_NEAR(r.deformation_energy_j / 0.23e-3, 1.0, 0.10);
  EXPECT_NEAR(r.restitution_measured, 0.4, 0.02);
  // mean forces against impulse-momentum (Eq. 5.22-5.23)
  EXPECT_NEAR(r.mean_normal_force_n / r.impulse_normal_force_n, 1.0, 0.02);
  EXPECT_NEAR(r.mean_normal_force_n / 28.4, 1.0, 0.10);
  EXPECT_LE(r.mean_tangential_force_n, 0.6 * r.mean_normal_force_n * 1.0001);
  EXPECT_NEAR(r.mean_tangential_force_n / 17.2, 1.0, 0.20);
}

TEST(Impact, AgreesWithIndependentFineStepIntegration) {
  const RefImpact ref = reference_impact(30, 1e-9);
  EXPECT_NEAR(ref.ec, 0.18e-3, 0.01e-3);   // SPEC S2 figures
  EXPECT_NEAR(ref.ed, 0.235e-3, 0.005e-3);
  EXPECT_NEAR(ref.tc, 12.8e-6, 0.2e-6);
  EXPECT_NEAR(ref.e, 0.40, 0.01);
  CaseParams p = impact_defaults();
  p.dt_s = 2e-7;
  const ImpactResult r = run_impact(p);
  EXPECT_NEAR(r.cutting_energy_j / ref.ec, 1.0, 0.03);
  EXPECT_NEAR(r.deformation_energy_j / ref.ed, 1.0, 0.03);
  EXPECT_NEAR(r.contact_time_s / ref.tc, 1.0, 0.03);
  // also at the thesis step the deformation energy is within 3 %
  const ImpactResult r6 = run_impact(impact_defaults());
  EXPECT_NEAR(r6.deformation_energy_j / ref.ed, 1.0, 0.03);
  EXPECT_NEAR(r6.cutting_energy_j / ref.ec, 1.0, 0.05);
}

TEST(Impact, AngleDependence) {
  std::vector<double> angles = {5, 10, 15, 20, 30, 45, 60}, ec, ed;
  for (double a : angles) {
    CaseParams p = impact_defaults();
    p.dt_s = 2e-7;
    p.angle_deg = a;
    const ImpactResult r = run_impact(p);
    ec.push_back(r.cutting_energy_j);
    ed.push_back(r.deformation_energy_j);
  }
  const size_t imax = static_cast<size_t>(std::max_element(ec.begin(), ec.end()) - ec.begin());
  EXPECT_GE(angles[imax], 15);
  EXPECT_LE(angles[imax], 30);
  EXPECT_LT(ec.back(), 0.5 * ec[imax]);  // steep fall by 60 deg
  for (size_t k = 1; k < ed.size(); ++k) EXPECT_GT(ed[k], ed[k - 1]) << angles[k];
}

// --- Hertz head-on ------------------------------------------------------------

TEST(HertzRebound, RestitutionMatchesInput) {
  for (double e : {0.1, 0.2, 0.4, 0.6, 0.8, 0.99}) {
    CaseParams p = hertz_rebound_defaults();
    p.restitution = e;
    const ReboundResult r = run_hertz_rebound(p);
    EXPECT_NEAR(r.restitution_measured / e, 1.0, 0.02) << "e = " << e;
  }
}

TEST(HertzRebound, NearlyElasticMatchesHertzTheory) {
  CaseParams p = hertz_rebound_defaults();
  p.restitution = 0.99;
  for (double v : {0.5, 1.0, 3.0}) {
    p.velocity_m_s = v;
    const ReboundResult r = run_hertz_rebound(p);
    EXPECT_NEAR(r.contact_time_s / r.contact_time_analytic_s, 1.0, 0.03) << v;
    EXPECT_NEAR(r.peak_overlap_m / r.peak_overlap_analytic_m, 1.0, 0.03) << v;
  }
}

TEST(Verify, UnknownSetKeyIsAnError) {
  CaseParams p = impact_defaults();
  EXPECT_THROW(p.apply({{"radius", "1"}}), bionicwear::InputError);
  EXPECT_THROW(p.apply({{"radius_m", "-1"}}), bionicwear::InputError);
}
