#pragma once
// A tiny scenario shared by the scenario tests and the hostile-input suite:
// a moving steel floor 80 x 80 mm, a factory of ore spheres (r 2-3 mm,
// ~150 particles) for 0.01 s, a plane sensor; 0.03 s, well under a second.
namespace bionicwear::testdata {

inline const char* const kTinyScenario = R"(
[simulation]
duration = 0.03
dt_rayleigh_fraction = 0.5
seed = 3
[output]
every = 0.005
vtk_every = 0.01
[[materials]]
name = "ore"
density = 4865.0
shear_modulus = 0.65e9
poisson = 0.24
[[materials]]
name = "steel"
density = 7932.0
shear_modulus = 78e9
poisson = 0.3
archard_alpha = 3e-13
eps_cutting = 1.3e7
eps_deformation = 2.8e7
[[pairs]]
materials = ["ore", "ore"]
restitution = 0.45
friction = 0.41
rolling_friction = 0.22
[[pairs]]
materials = ["ore", "steel"]
restitution = 0.4
friction = 0.46
rolling_friction = 0.3
[[walls]]
name = "floor"
material = "steel"
zone = "bottom"
plane = { origin = [-0.04, -0.04, 0.0], u = [0.08, 0.0, 0.0], v = [0.0, 0.08, 0.0] }
mesh_size = 0.005
[walls.motion]
velocity = [0.2, 0.0, 0.0]
[[factories]]
material = "ore"
box_min = [-0.02, -0.02, 0.004]
box_max = [0.02, 0.02, 0.03]
count_rate = 20000.0
velocity = [0.0, 0.0, -0.5]
radii = [0.002, 0.003]
interval = 0.002
stop = 0.01
[[sensors]]
name = "plane"
point = [0.0, 0.0, 0.01]
normal = [0.0, 0.0, -1.0]
)";

}  // namespace bionicwear::testdata
