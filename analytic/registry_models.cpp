// The table of analytic models behind `bionicwear analytic`.  Each row:
// name, equations, description, parameters (unit, thesis default, domain),
// and a lambda mapping resolved inputs to named outputs by calling the
// physics functions of the model headers.
#include <cmath>

#include "analytic/chute_flow.hpp"
#include "analytic/contact_models.hpp"
#include "analytic/detail/checks.hpp"
#include "analytic/registry.hpp"
#include "analytic/registry_rows.hpp"

namespace bionicwear::analytic::detail {

namespace {
constexpr double kInfinity = std::numeric_limits<double>::infinity();

Model roberts_chute_model() {
  Model m;
  m.name = "roberts-chute";
  m.equations = "6.1-6.3 (2.41-2.46)";
  m.description =
      "Sliding-wear rate of a bulk stream on a curved chute bottom (Roberts' chute flow). "
      "Q = alpha q_b Int_{theta_start}^{theta_end} [v^2 + R1 g sin theta] dtheta (Eq. 6.1) with "
      "v^2 from Eq. 6.2 (exp(-2 mu_e theta) form) and Gamma from v = v0 at theta0 (Eq. 6.3); theta is "
      "the chute slope from the vertical. Integrated by adaptive Gauss-Kronrod quadrature. Defaults: "
      "thesis S3 zone 2 (expects 1.68e-10 m^3/s, Gamma -4.68).";
  m.parameters = {
      {"R1", "m", 2.0, positive(), "radius of the curved chute bottom (S3: 2.0 m)"},
      {"mu_e", "-", 0.47, non_negative(), "equivalent friction factor, Eq. 2.43 (S3: 0.47)"},
      {"v0", "m/s", 5.34, non_negative(), "stream speed at theta0 (S3: 5.34 m/s)"},
      {"theta0_deg", "deg", 28.36, interval(0, 90), "slope angle where v = v0 (S3: 28.36 deg)"},
      {"theta_start_deg", "deg", 35.34, interval(0, 90), "start of the wear zone (S3 zone 2: 35.34 deg)"},
      {"theta_end_deg", "deg", 64.15, interval(0, 90), "end of the wear zone (S3 zone 2: 64.15 deg)"},
      {"q_b", "kg/s", 27.78, non_negative(), "mass flow rate (S3: 27.78 kg/s = 100 t/h)"},
      {"alpha", "m^2/N", 3.0e-13, non_negative(), "sliding-wear coefficient (mild steel: 3.0e-13)"},
      {"g", "m/s^2", 9.81, positive(), "gravitational acceleration"},
  };
  m.evaluate = [](const Inputs& in) {
    ChuteFlowInputs c;
    c.radius_m = in.at("R1");
    c.friction = in.at("mu_e");
    c.entry_speed_m_s = in.at("v0");
    c.entry_angle_rad = deg2rad(in.at("theta0_deg"));
    c.start_angle_rad = deg2rad(in.at("theta_start_deg"));
    c.end_angle_rad = deg2rad(in.at("theta_end_deg"));
    c.mass_flow_kg_s = in.at("q_b");
    c.wear_coefficient_m2_n = in.at("alpha");
    c.gravity_m_s2 = in.at("g");
    const auto r = roberts_chute_wear(c);
    return Outputs{{"gamma", r.gamma_m2_s2},
                   {"wear_rate_m3_s", r.wear_rate_m3_s},
                   {"wear_rate_closed_form_m3_s", r.wear_rate_closed_form_m3_s},
                   {"quadrature_error_m3_s", r.quadrature_error_m3_s},
                   {"integral_m2_s2", r.integral_m2_s2},
                   {"wear_rate_printed_eq_2_42_m3_s", r.wear_rate_eq_2_42_m3_s},
                   {"v_start_m_s", r.speed_start_m_s},
                   {"v_end_m_s", r.speed_end_m_s},
                   {"min_v2_m2_s2", r.min_v2_m2_s2}};
  };
  return m;
}

Model curved_chute_model() {
  Model m;
  m.name = "curved-chute-wear";
  m.equations = "2.41-2.46";
  m.description =
      "Chapter-2 form of the curved-chute sliding-wear rate: Q = (kappa1/H_e) q_b Int_0^{theta_m} "
      "[v^2 + R1 g sin theta] dtheta (Eq. 2.41) with v = v0 at theta = 0. Uses the exp(-2 mu_e theta) "
      "solution (Eq. 2.42 prints exp(-mu_e theta), which does not solve the flow equation; the "
      "printed-form result is also reported, equal to the closed form Eq. 2.46).";
  m.parameters = {
      {"R1", "m", 2.0, positive(), "radius of the curved chute bottom"},
      {"mu_e", "-", 0.47, non_negative(), "equivalent friction factor, Eq. 2.43"},
      {"v0", "m/s", std::nullopt, non_negative(), "stream speed at theta = 0 (Eq. 2.44)"},
      {"theta_m_deg", "deg", std::nullopt, interval(0, 90, true, false), "slope angle where the stream leaves"},
      {"q_b", "kg/s", 27.78, non_negative(), "mass flow rate"},
      {"kappa1", "-", std::nullopt, non_negative(), "dimensionless wear coefficient (Eq. 2.2)"},
      {"H_e", "Pa", 1.38e9, positive(), "surface hardness (mild steel 1.38 GPa)"},
      {"g", "m/s^2", 9.81, positive(), "gravitational acceleration"},
  };
  m.evaluate = [](const Inputs& in) {
    ChuteFlowInputs c;
    c.radius_m = in.at("R1");
    c.friction = in.at("mu_e");
    c.entry_speed_m_s = in.at("v0");
    c.entry_angle_rad = 0.0;
    c.start_angle_rad = 0.0;
    c.end_angle_rad = deg2rad(in.at("theta_m_deg"));
    c.mass_flow_kg_s = in.at("q_b");
    c.wear_coefficient_m2_n = in.at("kappa1") / in.at("H_e");
    c.gravity_m_s2 = in.at("g");
    const auto r = roberts_chute_wear(c);
    return Outputs{{"alpha_m2_n", c.wear_coefficient_m2_n},
                   {"wear_rate_m3_s", r.wear_rate_m3_s},
                   {"wear_rate_closed_form_m3_s", r.wear_rate_closed_form_m3_s},
                   {"wear_rate_printed_eq_2_46_m3_s", r.wear_rate_eq_2_42_m3_s},
                   {"v_end_m_s", r.speed_end_m_s}};
  };
  return m;
}

Model chute_feed_model() {
  Model m;
  m.name = "chute-feed";
  m.equations = "2.43-2.45";
  m.description =
      "Inputs of the curved-chute model: equivalent friction mu_e = mu_s (1 + varpi b1/B1) (Eq. 2.43) "
      "and the feed speed v0 = sqrt(vx0^2 + vy0^2), vy0 = g (h1 + r1)/vx0 (Eq. 2.44-2.45; the printed "
      "Eq. 2.45 is already v0).";
  m.parameters = {
      {"mu_s", "-", std::nullopt, non_negative(), "wall friction coefficient bulk/chute"},
      {"varpi", "-", 0.5, interval(0, 1), "pressure ratio (Roberts: 0.4-0.6)"},
      {"b1", "m", std::nullopt, non_negative(), "stream depth (Fig. 2.18)"},
      {"B1", "m", 0.3, positive(), "chute bottom width (S3: 0.3 m)"},
      {"vx0", "m/s", 0.2, positive(), "horizontal feed speed (S3: 0.2 m/s)"},
      {"h1_plus_r1", "m", std::nullopt, non_negative(), "horizontal distance feeder to chute, h1 + r1 (Fig. 2.17b, not in the text)"},
      {"g", "m/s^2", 9.81, positive(), "gravitational acceleration"},
  };
  m.evaluate = [](const Inputs& in) {
    const double mu = equivalent_friction(in.at("mu_s"), in.at("varpi"), in.at("b1"), in.at("B1"));
    const auto f = chute_feed_velocity(in.at("vx0"), in.at("h1_plus_r1"), in.at("g"));
    return Outputs{{"mu_e", mu}, {"vy0_m_s", f.vy0_m_s}, {"v0_m_s", f.v0_m_s}};
  };
  return m;
}

Model rayleigh_model() {
  Model m;
  m.name = "rayleigh-step";
  m.equations = "5.17";
  m.description =
      "Rayleigh time step t_R = pi r_p sqrt(rho_p/G_p)/(0.1631 nu_p + 0.8766). Defaults: the thesis "
      "iron-ore sphere (r 2 mm, 4850 kg/m^3, 65 GPa, 0.24): 1.874e-6 s (thesis: 3.5e-6 s = 187 % t_R).";
  m.parameters = {
      {"r_p", "m", 0.002, positive(), "particle radius (ch. 5: 2 mm)"},
      {"rho_p", "kg/m^3", 4850.0, positive(), "particle density (ch. 5: 4850)"},
      {"G_p", "Pa", 65e9, positive(), "particle shear modulus (iron ore 65 GPa)"},
      {"nu_p", "-", 0.24, interval(-1, 0.5, true, true), "particle Poisson ratio (iron ore 0.24)"},
      {"fraction", "-", 1.0, positive(), "fraction of t_R to report as dt (e.g. 0.8)"},
  };
  m.evaluate = [](const Inputs& in) {
    const double tr = rayleigh_time_step(in.at("r_p"), in.at("rho_p"), in.at("G_p"), in.at("nu_p"));
    return Outputs{{"t_rayleigh_s", tr}, {"dt_s", in.at("fraction") * tr}};
  };
  return m;
}

Model hertz_impact_model() {
  Model m;
  m.name = "hertz-impact";
  m.equations = "5.20-5.23, Table 5.2";
  m.description =
      "Single-sphere oblique impact on a flat wall: Hertz effective modulus (Table 5.2), head-on "
      "elastic contact time t_c = 2.87 (m*^2/(R* E*^2 v_n))^(1/5) (Eq. 5.20) and peak overlap at the "
      "normal speed v_n = v_p sin beta, and impulse-momentum mean forces F_n = m (v_n0 + v_n1)/t_c, "
      "F_t = mu F_n (Eq. 5.21-5.23). t_c = 0 uses Eq. 5.20. Defaults: thesis S2 (Table 5.12; thesis "
      "28.4 N / 17.2 N with an unprinted t_c).";
  m.parameters = {
      {"r_p", "m", 0.002, positive(), "particle radius (S2: 2 mm)"},
      {"rho_p", "kg/m^3", 4850.0, positive(), "particle density (S2: 4850)"},
      {"G_p", "Pa", 65e9, positive(), "particle shear modulus"},
      {"nu_p", "-", 0.24, interval(-1, 0.5, true, true), "particle Poisson ratio"},
      {"G_g", "Pa", 78e9, positive(), "wall shear modulus (mild steel 78 GPa)"},
      {"nu_g", "-", 0.30, interval(-1, 0.5, true, true), "wall Poisson ratio (mild steel 0.30)"},
      {"v_p", "m/s", 3.0, positive(), "impact speed (S2: 3 m/s)"},
      {"beta_deg", "deg", 30.0, interval(0, 90, true, false), "impact angle from the surface (S2: 30 deg)"},
      {"e", "-", 0.4, interval(0, 1, true, false), "coefficient of restitution (S2: 0.4)"},
      {"mu_st", "-", 0.6, non_negative(), "static friction (S2: 0.6)"},
      {"t_c", "s", 0.0, non_negative(), "contact time for Eq. 5.22; 0 = Hertz Eq. 5.20"},
  };
  m.evaluate = [](const Inputs& in) {
    const double es = effective_modulus_from_shear(in.at("G_p"), in.at("nu_p"), in.at("G_g"), in.at("nu_g"));
    const double mass = sphere_mass(in.at("r_p"), in.at("rho_p"));
    const double beta = deg2rad(in.at("beta_deg"));
    const double vn = in.at("v_p") * std::sin(beta);
    const auto h = hertz_impact(mass, in.at("r_p"), es, vn);
    const double tc = in.at("t_c") > 0.0 ? in.at("t_c") : h.contact_time_s;
    const auto f = impulse_momentum_forces(mass, in.at("v_p"), beta, in.at("e"), in.at("mu_st"), tc);
    const double gs = effective_shear_modulus(in.at("G_p"), in.at("nu_p"), in.at("G_g"), in.at("nu_g"));
    return Outputs{{"E_star_pa", es},
                   {"G_star_pa", gs},
                   {"m_p_kg", mass},
                   {"v_n_in_m_s", f.normal_speed_in_m_s},
                   {"v_n_out_m_s", f.normal_speed_out_m_s},
                   {"t_c_hertz_s", h.contact_time_s},
                   {"delta_max_m", h.max_overlap_m},
                   {"F_max_n", h.max_force_n},
                   {"t_c_used_s", tc},
                   {"F_n_mean_n", f.normal_force_n},
                   {"F_t_mean_n", f.tangential_force_n},
                   {"normal_impulse_n_s", f.normal_impulse_n_s},
                   {"t_rayleigh_s", rayleigh_time_step(in.at("r_p"), in.at("rho_p"), in.at("G_p"), in.at("nu_p"))}};
  };
  return m;
}

}  // namespace

std::vector<Model> build_models() {
  std::vector<Model> all = {roberts_chute_model(), curved_chute_model(), chute_feed_model(),
                            rayleigh_model(), hertz_impact_model()};
  append_more_models(all);
  return all;
}

}  // namespace bionicwear::analytic::detail
