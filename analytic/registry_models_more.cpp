// Registry rows for the sliding, erosion, impact-chute, indentation and
// thermal models (thesis ch. 2, 4.2.5, 5.2, 7.2).
#include <cmath>

#include "analytic/abrasive_factors.hpp"
#include "analytic/contact_models.hpp"
#include "analytic/detail/checks.hpp"
#include "analytic/erosion.hpp"
#include "analytic/flash_temperature.hpp"
#include "analytic/impact_chute.hpp"
#include "analytic/indentation.hpp"
#include "analytic/registry_rows.hpp"
#include "analytic/sliding_wear.hpp"

namespace bionicwear::analytic::detail {

namespace {

const std::optional<double> kRequired = std::nullopt;
// Mass of the thesis's single particle (r = 2 mm, 4850 kg/m^3), kg.
const double kS2Mass = 4850.0 * 4.0 / 3.0 * kPi * 0.002 * 0.002 * 0.002;
// Young's moduli from G and nu: ore 2*65*1.24 GPa, mild steel 2*78*1.3 GPa.
constexpr double kOreE = 161.2e9, kSteelE = 202.8e9;

Domain poisson_domain() { return interval(-1, 0.5, true, true); }
Domain beta_domain() { return interval(0, 90, true, false); }
Domain fraction_domain() { return interval(0, 1); }

// Impact parameters shared by the single-particle erosion models.
std::vector<Parameter> impact_params() {
  return {{"m_p", "kg", kS2Mass, positive(), "particle mass (default: S2 sphere r 2 mm, 4850 kg/m^3); m_b for bulk"},
          {"v_p", "m/s", 3.0, non_negative(), "impact speed (S2: 3 m/s)"},
          {"beta_deg", "deg", 30.0, beta_domain(), "impact angle from the surface (S2: 30 deg)"}};
}
std::vector<Parameter> elastic_params() {
  return {{"E_p", "Pa", kOreE, positive(), "particle Young's modulus (iron ore 2 G (1+nu) = 161.2 GPa)"},
          {"nu_p", "-", 0.24, poisson_domain(), "particle Poisson ratio (iron ore 0.24)"},
          {"E_e", "Pa", kSteelE, positive(), "surface Young's modulus (mild steel 202.8 GPa)"},
          {"nu_e", "-", 0.30, poisson_domain(), "surface Poisson ratio (mild steel 0.30)"}};
}
std::vector<Parameter> concat(std::vector<Parameter> a, const std::vector<Parameter>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

Model make(std::string name, std::string eq, std::string desc, std::vector<Parameter> params,
           std::function<Outputs(const Inputs&)> f) {
  return Model{std::move(name), std::move(eq), std::move(desc), std::move(params), std::move(f)};
}

// ---------------------------------------------------------------- sliding
void add_sliding(std::vector<Model>& all) {
  all.push_back(make(
      "transient-sliding", "2.1", "Transient sliding wear W = A0 (1 - exp(-B0 l_s)).",
      {{"A0", "m^3", kRequired, non_negative(), "asymptotic transient wear volume"},
       {"B0", "1/m", kRequired, non_negative(), "decay constant"},
       {"l_s", "m", kRequired, non_negative(), "sliding distance in the transient state"}},
      [](const Inputs& in) {
        return Outputs{{"volume_m3", transient_sliding_wear(in.at("A0"), in.at("B0"), in.at("l_s"))}};
      }));
  all.push_back(make(
      "archard", "2.2-2.3",
      "Archard steady sliding wear W = kappa1 F_n l_s/H_e = alpha F_n l_s; kappa1 = alpha H_e; mass = W rho_e.",
      {{"alpha", "m^2/N", 3.0e-13, non_negative(), "coefficient of sliding wear (mild steel 3.0e-13, ch. 4)"},
       {"F_n", "N", kRequired, non_negative(), "normal force"},
       {"l_s", "m", kRequired, non_negative(), "sliding distance"},
       {"H_e", "Pa", 1.38e9, positive(), "surface hardness (mild steel 1.38 GPa)"},
       {"rho_e", "kg/m^3", 7932.0, positive(), "surface density (mild steel 7932)"}},
      [](const Inputs& in) {
        const double w = archard_wear(in.at("alpha"), in.at("F_n"), in.at("l_s"));
        return Outputs{{"volume_m3", w}, {"mass_kg", w * in.at("rho_e")}, {"kappa1", in.at("alpha") * in.at("H_e")}};
      }));
  all.push_back(make(
      "archard-kappa", "2.2, Sec. 2.3.1",
      "Dimensionless Archard coefficient from the wear models of Fig. 2.10-2.11: kappa1 = phi1/3 (hemispherical "
      "asperities) or 2 phi2/(pi tan theta1) (conical tip); alpha = kappa1/H_e.",
      {{"phi", "-", kRequired, fraction_domain(), "fraction of the displaced volume removed (phi1 or phi2)"},
       {"theta1_deg", "deg", 45.0, interval(0, 90, true, true), "cone angle of Fig. 2.11"},
       {"H_e", "Pa", 1.38e9, positive(), "surface hardness (mild steel 1.38 GPa)"}},
      [](const Inputs& in) {
        const double ka = archard_kappa_asperity(in.at("phi"));
        const double kc = archard_kappa_cone(in.at("phi"), deg2rad(in.at("theta1_deg")));
        return Outputs{{"kappa1_asperity", ka},
                       {"kappa1_cone", kc},
                       {"alpha_asperity_m2_n", ka / in.at("H_e")},
                       {"alpha_cone_m2_n", kc / in.at("H_e")}};
      }));
  all.push_back(make(
      "pin-on-disk", "2.3, 5.7 (S1, Table 5.9)",
      "Archard on the thesis pin-on-disk: F_n = F_body + m g, m = rho (4/3) pi r^3; W = alpha F_n l per "
      "revolution and over the whole distance. Defaults S1: 4.50e-12 m^3 per revolution, 5.859e-9 m^3 over 180 m.",
      {{"F_body", "N", 5.0, non_negative(), "applied body force (S1: 5 N)"},
       {"r_p", "m", 0.002, positive(), "particle radius (S1: 2 mm)"},
       {"rho_p", "kg/m^3", 4850.0, positive(), "particle density (S1: 4850)"},
       {"g", "m/s^2", 9.81, non_negative(), "gravity (0 to drop the weight)"},
       {"alpha", "m^2/N", 6.51e-12, non_negative(), "coefficient of sliding wear (S1: 6.51e-12, Eq. 5.10)"},
       {"l_rev", "m", 0.1382, positive(), "track length per revolution (22 mm radius: 0.1382 m)"},
       {"distance", "m", 180.0, non_negative(), "total sliding distance (S1: 180 m)"}},
      [](const Inputs& in) {
        const double m = sphere_mass(in.at("r_p"), in.at("rho_p"));
        const double f = in.at("F_body") + m * in.at("g");
        return Outputs{{"particle_mass_kg", m},
                       {"F_n_n", f},
                       {"volume_per_rev_m3", archard_wear(in.at("alpha"), f, in.at("l_rev"))},
                       {"revolutions", in.at("distance") / in.at("l_rev")},
                       {"volume_total_m3", archard_wear(in.at("alpha"), f, in.at("distance"))}};
      }));
  all.push_back(make(
      "bulk-sliding", "2.4-2.6",
      "Bulk sliding wear: square packing N_p = A_b/d_p^2, F_n = P d_p^2 per particle, W = kappa1 P A_b l_s/H_e.",
      {{"kappa1", "-", kRequired, non_negative(), "dimensionless wear coefficient"},
       {"P", "Pa", kRequired, non_negative(), "mean contact pressure"},
       {"A_b", "m^2", kRequired, non_negative(), "contact area"},
       {"d_p", "m", 0.003, positive(), "particle diameter (d50 = 3 mm)"},
       {"H_e", "Pa", 1.38e9, positive(), "surface hardness (mild steel 1.38 GPa)"},
       {"l_s", "m", kRequired, non_negative(), "sliding distance"}},
      [](const Inputs& in) {
        const auto b = bulk_sliding_wear(in.at("kappa1"), in.at("P"), in.at("A_b"), in.at("d_p"), in.at("H_e"),
                                         in.at("l_s"));
        return Outputs{{"N_p", b.particle_count}, {"F_n_per_particle_n", b.force_per_particle_n}, {"volume_m3", b.volume_m3}};
      }));
}

// Rolling, brittle sliding and the chute-flow factors (Eqs. 2.7-2.18).
void add_sliding_factors(std::vector<Model>& all) {
  all.push_back(make(
      "rolling-wear", "2.7-2.11",
      "Rolling (three-body) wear: N_c = (eps_C/eps_P)^upsilon (2.8), kappa2 = phi3 z1 N_i/(3 pi N_c d_p) (2.9), "
      "W_p = phi3 F_n z1 N_i l_r/(3 pi H_e N_c d_p) (2.7), bulk rolling kappa2 P A_b l_r/H_e (2.10) and combined "
      "sliding + rolling (2.11).",
      {{"phi3", "-", kRequired, fraction_domain(), "volume fraction removed after N_c indentations"},
       {"F_n", "N", kRequired, non_negative(), "normal force per particle"},
       {"z1", "m", kRequired, non_negative(), "indentation depth"},
       {"N_i", "-", kRequired, non_negative(), "indentations per particle rotation"},
       {"l_r", "m", kRequired, non_negative(), "rolling distance"},
       {"H_e", "Pa", 1.38e9, positive(), "surface hardness (mild steel 1.38 GPa)"},
       {"eps_C", "-", kRequired, positive(), "critical failure strain"},
       {"eps_P", "-", kRequired, positive(), "mean plastic strain per indentation"},
       {"upsilon", "-", 1.0, interval(1, 2), "Coffin-Manson exponent: 1 strain accumulation, 2 fatigue"},
       {"d_p", "m", 0.003, positive(), "particle diameter (d50 = 3 mm)"},
       {"P", "Pa", 0.0, non_negative(), "mean pressure for the bulk forms"},
       {"A_b", "m^2", 0.0, non_negative(), "contact area for the bulk forms"},
       {"kappa1", "-", 0.0, non_negative(), "sliding coefficient for Eq. 2.11"},
       {"l_s", "m", 0.0, non_negative(), "sliding distance for Eq. 2.11"}},
      [](const Inputs& in) {
        RollingInputs r{in.at("phi3"), in.at("F_n"), in.at("z1"),    in.at("N_i"), in.at("l_r"),
                        in.at("H_e"),  in.at("eps_C"), in.at("eps_P"), in.at("upsilon"), in.at("d_p"),
                        in.at("P"),    in.at("A_b"), in.at("kappa1"), in.at("l_s")};
        const auto w = rolling_wear(r);
        return Outputs{{"N_c", w.cycles_to_failure},       {"kappa2", w.kappa2},
                       {"particle_volume_m3", w.particle_volume_m3}, {"bulk_rolling_m3", w.bulk_rolling_m3},
                       {"bulk_sliding_m3", w.bulk_sliding_m3},     {"bulk_abrasive_m3", w.bulk_abrasive_m3}};
      }));
  all.push_back(make(
      "brittle-sliding", "2.16-2.18, Table 2.1",
      "Brittle (lateral-crack) sliding wear W = lambda F_n^u/(K_IC^v H_e^w) (E_e/H_e)^x l_s per particle with "
      "F_n = P d_p^2, and for the bulk N_p = A_b/d_p^2 times that (2.17 = 2.18). exponent_set: 1 Evans & "
      "Wilshaw (5/4, 3/4, 1/2, 0), 2 Evans (7/6, 2/3, 1/2, 0), 3 Marshall, Lawn & Evans (9/8, 1/2, 5/8, 3/4).",
      {{"exponent_set", "-", 1.0, integers(1, 3), "row of Table 2.1"},
       {"lambda", "(SI, set-dependent)", kRequired, non_negative(), "prefactor"},
       {"P", "Pa", kRequired, non_negative(), "mean contact pressure"},
       {"d_p", "m", 0.003, positive(), "particle diameter"},
       {"A_b", "m^2", kRequired, non_negative(), "contact area"},
       {"K_IC", "Pa m^0.5", kRequired, positive(), "fracture toughness"},
       {"H_e", "Pa", kRequired, positive(), "surface hardness"},
       {"E_e", "Pa", kRequired, positive(), "surface Young's modulus"},
       {"l_s", "m", kRequired, non_negative(), "sliding distance"}},
      [](const Inputs& in) {
        const int row = static_cast<int>(in.at("exponent_set"));
        const auto b = brittle_sliding_wear(row, in.at("lambda"), in.at("P"), in.at("d_p"), in.at("A_b"),
                                            in.at("K_IC"), in.at("H_e"), in.at("E_e"), in.at("l_s"));
        const auto x = brittle_sliding_exponents(row);
        return Outputs{{"u", x.u}, {"v", x.v}, {"w", x.w}, {"x", x.x},
                       {"particle_volume_m3", b.particle_volume_m3},
                       {"bulk_volume_m3", b.bulk_volume_m3},
                       {"bulk_volume_eq_2_18_m3", b.bulk_volume_2_18_m3}};
      }));
  all.push_back(make(
      "roberts-straight-factor", "2.12",
      "Roberts' relative abrasive-wear factor for bins, silos and straight chutes f = sigma_e v_s tan(theta_w)/sigma_l.",
      {{"sigma_e", "Pa", kRequired, non_negative(), "normal pressure on the surface"},
       {"v_s", "m/s", kRequired, non_negative(), "sliding speed"},
       {"theta_w_deg", "deg", kRequired, interval(0, 90, false, true), "wall friction angle"},
       {"sigma_l", "(user)", 1.0, positive(), "linear wear factor (from a wear test of the lining)"}},
      [](const Inputs& in) {
        return Outputs{{"f_a_s", roberts_straight_factor(in.at("sigma_e"), in.at("v_s"), deg2rad(in.at("theta_w_deg")),
                                                         in.at("sigma_l"))}};
      }));
  all.push_back(make(
      "roberts-chute-factor", "2.13-2.15",
      "Roberts' relative abrasive-wear factor for curved and straight chutes f = q_b v_a tan(theta_w) J_n/(v_s B_c) "
      "with J_n = v_a^2/R1 + g sin(theta_L) (2.14; R1 = 0: straight chute, J_n = g sin(theta_L), 2.15).",
      {{"q_b", "kg/s", 27.78, non_negative(), "mass flow rate (100 t/h)"},
       {"v_a", "m/s", kRequired, non_negative(), "average stream speed at the section"},
       {"v_s", "m/s", kRequired, positive(), "sliding speed"},
       {"theta_w_deg", "deg", kRequired, interval(0, 90, false, true), "wall friction angle"},
       {"B_c", "m", 0.2, positive(), "chute width (S3: 0.2 m)"},
       {"R1", "m", 2.0, non_negative(), "chute radius (S3: 2.0 m); 0 = straight chute"},
       {"theta_L_deg", "deg", kRequired, interval(0, 90), "slope angle between stream velocity and gravity"},
       {"g", "m/s^2", 9.81, positive(), "gravitational acceleration"}},
      [](const Inputs& in) {
        const auto f = roberts_chute_factor(in.at("q_b"), in.at("v_a"), in.at("v_s"), deg2rad(in.at("theta_w_deg")),
                                            in.at("B_c"), in.at("R1"), deg2rad(in.at("theta_L_deg")), in.at("g"));
        return Outputs{{"J_n_m_s2", f.normal_acceleration_m_s2}, {"f_a_c", f.factor}};
      }));
}

// ---------------------------------------------------------------- erosion
void add_erosion(std::vector<Model>& all) {
  all.push_back(make(
      "finnie", "2.19-2.21",
      "Finnie's cutting wear W = (m v^2/2) zeta(beta): zeta = 2/(P_h psi C0)[sin 2b - (6/C0) sin^2 b] for "
      "beta <= beta0 = atan(C0/6), cos^2 b/(3 P_h psi) above; P_h from the Hertz treatment Eq. 2.21 unless given.",
      concat(concat(impact_params(),
                    {{"C0", "-", 2.0, positive(), "vertical/horizontal force ratio (thesis: close to 2)"},
                     {"psi", "-", kRequired, positive(), "contact height / indentation depth"},
                     {"rho_p", "kg/m^3", 4850.0, positive(), "particle density (for Eq. 2.21)"},
                     {"P_h", "Pa", 0.0, non_negative(), "horizontal contact pressure; 0 = Eq. 2.21"}}),
             elastic_params()),
      [](const Inputs& in) {
        const double b = deg2rad(in.at("beta_deg"));
        const double ph = in.at("P_h") > 0.0 ? in.at("P_h")
                                             : finnie_contact_pressure(in.at("rho_p"), in.at("E_p"), in.at("nu_p"),
                                                                       in.at("E_e"), in.at("nu_e"), in.at("v_p"), b);
        const auto r = finnie_cutting(in.at("m_p"), in.at("v_p"), b, in.at("C0"), in.at("psi"), ph);
        return Outputs{{"P_h_pa", ph}, {"beta0_deg", rad2deg(r.beta0_rad)}, {"zeta_per_pa", r.zeta_per_pa},
                       {"volume_m3", r.volume_m3}};
      }));
  all.push_back(make(
      "finnie-inertia", "2.21-2.22",
      "Finnie's cutting wear with particle rotation: k = 1 + m d^2/(4 I); zeta = C1/(P_h C0)[sin 2b - (2k/C0) "
      "sin^2 b] for beta <= beta0 = atan(C0/(2k)), C1 cos^2 b/(2 P_h k) above (printed tan{..}^-1 read as arctan).",
      concat(concat(impact_params(),
                    {{"C0", "-", 2.0, positive(), "vertical/horizontal force ratio (thesis: close to 2)"},
                     {"C1", "-", kRequired, non_negative(), "fraction of particles cutting ideally"},
                     {"inertia_ratio", "-", 2.5, non_negative(), "m d^2/(4 I); 2.5 for a solid sphere"},
                     {"rho_p", "kg/m^3", 4850.0, positive(), "particle density (for Eq. 2.21)"},
                     {"P_h", "Pa", 0.0, non_negative(), "horizontal contact pressure; 0 = Eq. 2.21"}}),
             elastic_params()),
      [](const Inputs& in) {
        const double b = deg2rad(in.at("beta_deg"));
        const double ph = in.at("P_h") > 0.0 ? in.at("P_h")
                                             : finnie_contact_pressure(in.at("rho_p"), in.at("E_p"), in.at("nu_p"),
                                                                       in.at("E_e"), in.at("nu_e"), in.at("v_p"), b);
        const auto r = finnie_inertia_cutting(in.at("m_p"), in.at("v_p"), b, in.at("C0"), in.at("C1"),
                                              in.at("inertia_ratio"), ph);
        return Outputs{{"P_h_pa", ph}, {"beta0_deg", rad2deg(r.beta0_rad)}, {"zeta_per_pa", r.zeta_per_pa},
                       {"volume_m3", r.volume_m3}};
      }));
  all.push_back(make(
      "bitter", "2.24-2.27, 2.29-2.30",
      "Bitter's cutting (2.24a below beta0, 2.24b above) and deformation (2.29) wear, total 2.30, with C2, C3, v_e "
      "from Eq. 2.25-2.27 as printed (Bitter's kgf-based constants; see docs). beta0_deg = 0: Bitter's "
      "transition v cos b0 = 2 eps_c C2 (v sin b0 - v_e)^2/sqrt(v sin b0). Below the elastic limit (v sin b < v_e) "
      "there is no wear.",
      concat(concat(impact_params(),
                    {{"rho_p", "kg/m^3", 4850.0, positive(), "particle density"},
                     {"Y_e", "Pa", 1.38e9 / 3.0, positive(), "elastic load limit (H_e/3, Eq. 5.11, mild steel)"},
                     {"eps_c", "J/m^3", kRequired, positive(), "cutting wear factor"},
                     {"eps_d", "J/m^3", kRequired, positive(), "deformation wear factor"},
                     {"g", "m/s^2", 9.81, positive(), "g of Eq. 2.25-2.26"},
                     {"beta0_deg", "deg", 0.0, interval(0, 90), "transition angle; 0 = auto (Bitter's condition)"}}),
             elastic_params()),
      [](const Inputs& in) {
        const auto c = bitter_constants(in.at("rho_p"), in.at("Y_e"), in.at("E_p"), in.at("nu_p"), in.at("E_e"),
                                        in.at("nu_e"), in.at("g"));
        const auto r = bitter_wear(in.at("m_p"), in.at("v_p"), deg2rad(in.at("beta_deg")), c, in.at("eps_c"),
                                   in.at("eps_d"), deg2rad(in.at("beta0_deg")));
        return Outputs{{"C2", c.c2}, {"C3", c.c3}, {"v_e_m_s", c.elastic_speed_m_s},
                       {"beta0_deg", rad2deg(r.beta0_rad)}, {"cutting_low_m3", r.cutting_low_m3},
                       {"cutting_high_m3", r.cutting_high_m3}, {"cutting_m3", r.cutting_m3},
                       {"deformation_m3", r.deformation_m3}, {"total_m3", r.total_m3}};
      }));
  all.push_back(make(
      "neilson-gilchrist", "2.28-2.30",
      "Neilson-Gilchrist cutting m v^2 cos^2 b sin(k0 b)/(2 eps_c) for beta <= beta0 = 90/k0 deg, m v^2 cos^2 "
      "b/(2 eps_c) above, plus Bitter's deformation m (v sin b - v_e)^2/(2 eps_d).",
      concat(impact_params(),
             {{"k0", "-", kRequired, interval(1, 1e300), "constant; beta0 = 90 deg/k0"},
              {"eps_c", "J/m^3", kRequired, positive(), "cutting wear factor"},
              {"eps_d", "J/m^3", kRequired, positive(), "deformation wear factor"},
              {"v_e", "m/s", 0.0, non_negative(), "elastic-limit speed (Eq. 2.27)"}}),
      [](const Inputs& in) {
        const auto r = neilson_gilchrist(in.at("m_p"), in.at("v_p"), deg2rad(in.at("beta_deg")), in.at("k0"),
                                         in.at("eps_c"), in.at("eps_d"), in.at("v_e"));
        return Outputs{{"beta0_deg", rad2deg(r.beta0_rad)}, {"cutting_m3", r.cutting},
                       {"deformation_m3", r.deformation}, {"total_m3", r.total}};
      }));
}

// Combined, fatigue and brittle erosion and the erosion factors (Eqs. 2.31-2.35, 2.53-2.54).
void add_erosion_combined(std::vector<Model>& all) {
  all.push_back(make(
      "oflynn", "2.31", "O'Flynn combined erosion W = m v^2/(eta1 eps_d) (kappa_c cos^4 b + kappa_d sin^2 b).",
      concat(impact_params(),
             {{"eta1", "-", kRequired, positive(), "material-removal efficiency"},
              {"eps_d", "J/m^3", kRequired, positive(), "deformation wear factor"},
              {"kappa_c", "-", kRequired, non_negative(), "cutting constant"},
              {"kappa_d", "-", kRequired, non_negative(), "deformation constant"}}),
      [](const Inputs& in) {
        return Outputs{{"volume_m3", oflynn_wear(in.at("m_p"), in.at("v_p"), deg2rad(in.at("beta_deg")), in.at("eta1"),
                                                 in.at("eps_d"), in.at("kappa_c"), in.at("kappa_d"))}};
      }));
  all.push_back(make(
      "mbabazi", "2.32", "Mbabazi erosion W = eta2 m rho_p^(1/2) v^3 sin^3 b / H_e^(3/2).",
      concat(impact_params(),
             {{"eta2", "-", kRequired, non_negative(), "overall coefficient"},
              {"rho_p", "kg/m^3", 4850.0, positive(), "particle density"},
              {"H_e", "Pa", 1.38e9, positive(), "surface hardness (mild steel 1.38 GPa)"}}),
      [](const Inputs& in) {
        return Outputs{{"volume_m3", mbabazi_wear(in.at("m_p"), in.at("v_p"), deg2rad(in.at("beta_deg")), in.at("eta2"),
                                                  in.at("rho_p"), in.at("H_e"))}};
      }));
  all.push_back(make(
      "fatigue-90", "2.33", "Normal-incidence erosion by low-cycle fatigue W = eta3 m rho_p^(1/2) v^3/(eps_C^2 H_e^(3/2)).",
      {{"m_p", "kg", kS2Mass, positive(), "particle mass (S2 sphere); m_b for bulk"},
       {"v_p", "m/s", 3.0, non_negative(), "impact speed"},
       {"eta3", "-", kRequired, non_negative(), "strained volume per dissipated energy ratio"},
       {"rho_p", "kg/m^3", 4850.0, positive(), "particle density"},
       {"eps_C", "-", kRequired, positive(), "critical strain"},
       {"H_e", "Pa", 1.38e9, positive(), "surface hardness (mild steel 1.38 GPa)"}},
      [](const Inputs& in) {
        return Outputs{{"volume_m3", fatigue90_wear(in.at("m_p"), in.at("v_p"), in.at("eta3"), in.at("rho_p"),
                                                    in.at("eps_C"), in.at("H_e"))}};
      }));
  all.push_back(make(
      "conveyor-loading-factor", "2.34",
      "Roberts' erosion factor at a belt loading point f = mu_b v_x rho_b v_y^2, v_x = v cos b, v_y = v sin b "
      "(= rho_b mu_b v^3 sin^2 b cos b). The printed right-hand side rho v^3 mu sin b cos^2 b is also reported.",
      {{"mu_b", "-", kRequired, non_negative(), "friction bulk solid / belt"},
       {"rho_b", "kg/m^3", kRequired, positive(), "bulk density"},
       {"v_p", "m/s", kRequired, non_negative(), "stream speed at the belt (relative)"},
       {"beta_deg", "deg", kRequired, beta_domain(), "impact angle from the belt surface"}},
      [](const Inputs& in) {
        const auto f = conveyor_loading_factor(in.at("mu_b"), in.at("rho_b"), in.at("v_p"), deg2rad(in.at("beta_deg")));
        return Outputs{{"v_x_m_s", f.vx_m_s}, {"v_y_m_s", f.vy_m_s}, {"f_e_l", f.factor}, {"f_e_l_printed", f.factor_printed}};
      }));
  all.push_back(make(
      "brittle-impact", "2.35, Table 2.3",
      "Brittle fracture by normal impact W = chi G_e^k m^l v^n H_e^p/(K_IC^q d_p^r) (E_e/H_e)^s; exponent_set: "
      "1 Evans & Wilshaw, 2 Marshall, Lawn & Evans, 3 Hilgraf.",
      {{"exponent_set", "-", 1.0, integers(1, 3), "row of Table 2.3"},
       {"chi", "(SI, set-dependent)", kRequired, non_negative(), "prefactor"},
       {"G_e", "Pa", kRequired, positive(), "G_e of Eq. 2.35 (as printed)"},
       {"m_p", "kg", kS2Mass, positive(), "particle mass; m_b for bulk"},
       {"v_p", "m/s", kRequired, non_negative(), "impact speed"},
       {"H_e", "Pa", kRequired, positive(), "surface hardness"},
       {"K_IC", "Pa m^0.5", kRequired, positive(), "fracture toughness"},
       {"d_p", "m", 0.003, positive(), "particle diameter"},
       {"E_e", "Pa", kRequired, positive(), "surface Young's modulus"}},
      [](const Inputs& in) {
        return Outputs{{"volume_m3", brittle_impact_wear(static_cast<int>(in.at("exponent_set")), in.at("chi"),
                                                         in.at("G_e"), in.at("m_p"), in.at("v_p"), in.at("H_e"),
                                                         in.at("K_IC"), in.at("d_p"), in.at("E_e"))}};
      }));
  all.push_back(make(
      "erosion-factors", "2.53-2.54",
      "Identify the deformation factor from a 90-degree test, eps_d = rho_e m (v90 - v_e)^2/(2 W_M90), and the "
      "cutting factor at angle beta from the total loss minus the Eq. 2.29 deformation part, eps_c = rho_e m v^2 "
      "cos^2 b/(2 (W_Me - W_Md)) (Eq. 2.54 prints cos b; also reported).",
      {{"rho_e", "kg/m^3", 7932.0, positive(), "target density (mild steel)"},
       {"m_b", "kg", kRequired, positive(), "mass of erodent in each test"},
       {"v_90", "m/s", kRequired, positive(), "impact speed of the 90-degree test"},
       {"W_M90", "kg", kRequired, positive(), "mass loss in the 90-degree test"},
       {"v_p", "m/s", kRequired, positive(), "impact speed of the oblique test"},
       {"beta_deg", "deg", kRequired, beta_domain(), "impact angle of the oblique test"},
       {"W_Me", "kg", kRequired, positive(), "total mass loss in the oblique test"},
       {"v_e", "m/s", 0.0, non_negative(), "elastic-limit speed (Eq. 2.27)"}},
      [](const Inputs& in) {
        const auto f = identify_erosion_factors(in.at("rho_e"), in.at("m_b"), in.at("v_90"), in.at("W_M90"),
                                                in.at("v_p"), deg2rad(in.at("beta_deg")), in.at("W_Me"), in.at("v_e"));
        return Outputs{{"eps_d_j_m3", f.eps_d_j_m3}, {"W_Md_kg", f.deformation_loss_kg}, {"eps_c_j_m3", f.eps_c_j_m3},
                       {"eps_c_printed_cos_j_m3", f.eps_c_printed_cos_j_m3}};
      }));
}

// ---------------------------------------------------------------- impact chute
void add_impact_chute(std::vector<Model>& all) {
  all.push_back(make(
      "impact-chute-trajectory", "2.49-2.52, 7.1-7.3",
      "Stream from the head pulley to the hood: v_p (2.49), e1 (2.50), impact angle beta = atan(v_px/v_py) - "
      "theta2 (2.51-2.52), and the mean impact forces F_N = q_b v_p sin(beta)(1 + e), F_T = mu F_N (7.2-7.3). "
      "Defaults S4 (Table 7.1-7.2); x0, h6 and l3 are not in the thesis and are reconstructed from its beta = "
      "8.71 deg and 37 N (docs/analytic.md).",
      {{"v_b", "m/s", 5.5, positive(), "belt speed (S4: 5.5 m/s)"},
       {"tau0_deg", "deg", 10.0, interval(0, 90, false, true), "belt inclination at discharge (S4: 10 deg)"},
       {"x0", "m", 2.1546, non_negative(), "horizontal travel beyond e1 (reconstructed)"},
       {"h6", "m", 0.1486, non_negative(), "h6 of Fig. 2.20 (reconstructed from e1 = 0.13 m, Eq. 2.50)"},
       {"r2", "m", 0.6, non_negative(), "head pulley radius (Table 7.1: 0.6 m)"},
       {"e3", "m", 1.42, non_negative(), "e3 of Table 7.1 (1.42 m)"},
       {"l3", "m", 1.7655, positive(), "l3 of Fig. 2.20 (reconstructed)"},
       {"g", "m/s^2", 9.81, positive(), "gravitational acceleration"},
       {"q_b", "kg/s", 27.78, non_negative(), "mass flow (S4: 27.78 kg/s)"},
       {"e", "-", 0.4, interval(0, 1, true, false), "restitution ore/steel (0.4)"},
       {"mu_st", "-", 0.46, non_negative(), "static friction ore/steel (0.46)"}},
      [](const Inputs& in) {
        ImpactChuteInputs c;
        c.belt_speed_m_s = in.at("v_b");
        c.discharge_angle_rad = deg2rad(in.at("tau0_deg"));
        c.x0_m = in.at("x0");
        c.h6_m = in.at("h6");
        c.pulley_radius_m = in.at("r2");
        c.e3_m = in.at("e3");
        c.l3_m = in.at("l3");
        c.gravity_m_s2 = in.at("g");
        const auto t = impact_chute_trajectory(c);
        const auto f = stream_impact_forces(in.at("q_b"), t.impact_speed_m_s, t.beta_rad, in.at("e"), in.at("mu_st"));
        return Outputs{{"e1_m", t.e1_m}, {"v_px_m_s", t.vpx_m_s}, {"v_py_m_s", t.vpy_m_s},
                       {"v_p_m_s", t.impact_speed_m_s}, {"theta2_deg", rad2deg(t.theta2_rad)},
                       {"beta_deg", rad2deg(t.beta_rad)}, {"F_N_n", f.normal_force_n}, {"F_T_n", f.tangential_force_n}};
      }));
  all.push_back(make(
      "impact-chute-wear", "2.47-2.48",
      "Erosion rate on the impact chute: Neilson-Gilchrist cutting + Bitter deformation with m -> q_b: "
      "Q = q_b v^2 cos^2 b sin(k0 b)/(2 eps_c) [beta <= 90/k0] or q_b v^2 cos^2 b/(2 eps_c), + q_b (v sin b - "
      "v_e)^2/(2 eps_d). eps in J/kg (thesis ch. 7: ilmenite on mild steel) gives kg/s; volume = mass/rho_e.",
      {{"q_b", "kg/s", 27.78, non_negative(), "mass flow (S4)"},
       {"v_b", "m/s", 6.28, non_negative(), "impact speed (reconstructed from 37 N, Eq. 7.2)"},
       {"beta_deg", "deg", 8.71, beta_domain(), "impact angle (S4: 8.71 deg)"},
       {"k0", "-", kRequired, interval(1, 1e300), "Neilson-Gilchrist constant (not given in the thesis)"},
       {"eps_c", "J/kg", 1.3e7, positive(), "cutting factor (ch. 7: 1.3e7 J/kg)"},
       {"eps_d", "J/kg", 2.8e7, positive(), "deformation factor (ch. 7: 2.8e7 J/kg)"},
       {"v_e", "m/s", 0.0, non_negative(), "elastic-limit speed (Eq. 2.27)"},
       {"rho_e", "kg/m^3", 7932.0, positive(), "chute density (mild steel)"}},
      [](const Inputs& in) {
        const auto r = neilson_gilchrist(in.at("q_b"), in.at("v_b"), deg2rad(in.at("beta_deg")), in.at("k0"),
                                         in.at("eps_c"), in.at("eps_d"), in.at("v_e"));
        const double rho = in.at("rho_e");
        return Outputs{{"beta0_deg", rad2deg(r.beta0_rad)}, {"cutting_kg_s", r.cutting},
                       {"deformation_kg_s", r.deformation}, {"wear_rate_kg_s", r.total},
                       {"wear_rate_m3_s", r.total / rho}, {"Lambda", in.at("eps_c") / in.at("eps_d")}};
      }));
}

// ---------------------------------------------------------------- indentation & thermal
void add_contact_and_thermal(std::vector<Model>& all) {
  all.push_back(make(
      "sphere-indentation", "5.10-5.16, A.1-A.10",
      "Sliding-wear coefficient of a sphere ploughing a ductile surface: delta/r = (pi H_e/(6 E*))^2 (5.14), "
      "A1 = [arcsin sqrt(x) - sqrt(x) + x^(3/2)] r^2 (A.7; A.8 prints arccos), F_n = (4/3) E* x^(3/2) r^2 (A.9), "
      "alpha = phi4 A1/F_n (5.10). reading: 1 arcsin (exact geometry), 2 arccos (A.8 as printed), 3 leading-order "
      "bracket x^(3/2) (reproduces the thesis's A0 = 3.74e-12 m^2 and alpha = 6.51e-12 m^2/N).",
      {{"H_e", "Pa", 1.38e9, positive(), "surface hardness (mild steel 1.38 GPa)"},
       {"E_star", "Pa", 96.74e9, positive(), "effective modulus (ore/steel 96.74 GPa)"},
       {"phi4", "-", 0.84, interval(0, 1, true, false), "area-loss fraction A2/A0 (thesis 0.84)"},
       {"r_p", "m", 0.003, positive(), "pin tip radius (3 mm)"},
       {"A3", "m^2", 4.13e-9, non_negative(), "net worn groove area after N_r revolutions (4.13e-9)"},
       {"N_r", "-", 1302.5, positive(), "revolutions (1302.5 = 180 m)"},
       {"reading", "-", 1.0, integers(1, 3), "A1 formula: 1 arcsin, 2 arccos, 3 leading order"}},
      [](const Inputs& in) {
        IndentationInputs c;
        c.hardness_pa = in.at("H_e");
        c.effective_modulus_pa = in.at("E_star");
        c.phi4 = in.at("phi4");
        c.radius_m = in.at("r_p");
        c.groove_loss_area_m2 = in.at("A3");
        c.revolutions = in.at("N_r");
        c.reading = static_cast<IndentationReading>(static_cast<int>(in.at("reading")));
        const auto r = sphere_indentation(c);
        return Outputs{{"delta_over_r", r.delta_over_r}, {"delta_m", r.delta_m},
                       {"P_m_pa", r.mean_pressure_pa}, {"F_n_n", r.force_n},
                       {"A1_arcsin_m2", r.a1_arcsin_m2}, {"A1_arccos_m2", r.a1_arccos_m2},
                       {"A1_leading_m2", r.a1_leading_m2}, {"A2_m2", r.a2_m2},
                       {"phi4_from_test", r.phi4_from_test}, {"alpha_m2_n", r.alpha_m2_n},
                       {"alpha_arcsin_m2_n", r.alpha_arcsin_m2_n}, {"alpha_arccos_m2_n", r.alpha_arccos_m2_n},
                       {"alpha_leading_m2_n", r.alpha_leading_m2_n}, {"alpha_from_test_m2_n", r.alpha_from_test_m2_n}};
      }));
  all.push_back(make(
      "flash-temperature", "4.9-4.15, Table 4.2",
      "Contact temperature rise of a pin-on-disk: heat flux U_r = mu F v/(pi a1^2), Peclet Pi = v a1 rho h/(2k), "
      "T0 = pi U_r/(rho h v); pin T_p = 0.5 Pi T0, disk T_d = 0.5 xi(Pi) Pi T0 (xi = 1 below Pi = 0.1), 1/T_c = "
      "1/T_p + 1/T_d. Defaults: test No. 26 (Table 4.3); thesis 13.02 / 2.47 / 2.11 K.",
      {{"rho_p", "kg/m^3", 4865.0, positive(), "particle density"},
       {"h_p", "J/(kg K)", 472.0, positive(), "particle specific heat"},
       {"k_p", "W/(m K)", 18.0, positive(), "particle conductivity"},
       {"rho_d", "kg/m^3", 7932.0, positive(), "disk density"},
       {"h_d", "J/(kg K)", 490.0, positive(), "disk specific heat"},
       {"k_d", "W/(m K)", 54.0, positive(), "disk conductivity"},
       {"mu_s", "-", 0.5, non_negative(), "sliding friction"},
       {"F_n", "N", 5.0, non_negative(), "normal force"},
       {"v_s", "m/s", 0.15, positive(), "sliding speed"},
       {"a1", "m", 0.0004, positive(), "contact radius"},
       {"xi", "-", 0.0, interval(0, 1), "xi(Pi) for the disk; 0 = interpolate Table 4.2 (thesis used 0.57)"}},
      [](const Inputs& in) {
        FlashTemperatureInputs c;
        c.particle = {in.at("rho_p"), in.at("h_p"), in.at("k_p")};
        c.disk = {in.at("rho_d"), in.at("h_d"), in.at("k_d")};
        c.friction = in.at("mu_s");
        c.normal_force_n = in.at("F_n");
        c.sliding_speed_m_s = in.at("v_s");
        c.contact_radius_m = in.at("a1");
        c.xi = in.at("xi");
        const auto r = flash_temperature(c);
        return Outputs{{"A_n_m2", r.contact_area_m2}, {"U_r_w_m2", r.heat_flux_w_m2},
                       {"Pi_p", r.peclet_particle}, {"T0_p_k", r.t0_particle_k}, {"T_p_k", r.rise_particle_k},
                       {"Pi_d", r.peclet_disk}, {"T0_d_k", r.t0_disk_k}, {"xi_d", r.xi_disk},
                       {"T_d_k", r.rise_disk_k}, {"T_c_k", r.rise_contact_k}};
      }));
}

}  // namespace

void append_more_models(std::vector<Model>& all) {
  add_sliding(all);
  add_sliding_factors(all);
  add_erosion(all);
  add_erosion_combined(all);
  add_impact_chute(all);
  add_contact_and_thermal(all);
}

}  // namespace bionicwear::analytic::detail
