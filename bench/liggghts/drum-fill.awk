# The initial fill of `bionicwear bench` (dem/cases/bench.cpp), as a LIGGGHTS
# data file (atom_style granular: id type diameter density x y z):
# NP spheres of radius 1.5 / 2.5 / 4.0 mm drawn by mass fractions
# 0.25 / 0.35 / 0.40, placed largest first by random sequential insertion
# without overlap (gap 0.05 mm, 0.5 mm from the mantle, 0.3 mm from the caps)
# below the height where the drum segment holds the spheres at 36 % solid
# fraction; same rules and limits as bench.cpp, its own random numbers.
#   awk -v NP=20000 -v SEED=1 -f drum-fill.awk > fill.data
BEGIN {
  if (NP == "") NP = 20000
  if (SEED == "") SEED = 1
  R = 0.13; L = 0.1; RHO = 4865; PI = atan2(0, -1)
  rad[1] = 1.5e-3; rad[2] = 2.5e-3; rad[3] = 4.0e-3
  mf[1] = 0.25; mf[2] = 0.35; mf[3] = 0.40
  ws = 0
  for (k = 1; k <= 3; ++k) ws += (w[k] = mf[k] / rad[k] ^ 3)
  srand(SEED)
  for (k = 1; k <= 3; ++k) cnt[k] = 0
  for (n = 0; n < NP; ++n) {
    u = rand() * ws
    k = (u < w[1]) ? 1 : (u < w[1] + w[2]) ? 2 : 3
    cnt[k]++
  }
  vol = 0
  for (k = 1; k <= 3; ++k) vol += cnt[k] * 4 / 3 * PI * rad[k] ^ 3
  Rin = R - 1e-3
  for (ztop = -Rin; ztop < Rin; ztop += 1e-3) {
    c = -ztop / Rin; th = 2 * atan2(sqrt(1 - c * c), c)
    if (0.5 * Rin * Rin * (th - sin(th)) * (L - 2e-3) * 0.36 >= vol) break
  }
  cell = 8.2e-3
  nx = int(2 * R / cell) + 2; ny = int(L / cell) + 2; nz = int(2 * R / cell) + 2
  np = 0
  for (k = 3; k >= 1; --k) for (m = 0; m < cnt[k]; ++m) {
    r = rad[k]; placed = 0
    ylo = -L / 2 + r + 0.3e-3; yhi = L / 2 - r - 0.3e-3; rlim = (R - r - 0.5e-3) ^ 2
    for (a = 0; a < 40000 && !placed; ++a) {
      x = -Rin + 2 * Rin * rand()
      y = ylo + (yhi - ylo) * rand()
      if (a < 20000) z = -Rin + (ztop + Rin) * rand()
      else z = -Rin * rand() * (a < 30000 ? 1 : -1)
      if (x * x + z * z > rlim) continue
      cx = int((x + R) / cell); cy = int((y + L / 2) / cell); cz = int((z + R) / cell)
      if (cx > nx - 1) cx = nx - 1; if (cy > ny - 1) cy = ny - 1; if (cz > nz - 1) cz = nz - 1
      ok = 1
      for (dz = -1; dz <= 1 && ok; ++dz) for (dy = -1; dy <= 1 && ok; ++dy) for (dx = -1; dx <= 1 && ok; ++dx) {
        key = (cz + dz) * 1000000 + (cy + dy) * 1000 + (cx + dx)
        nq = gn[key] + 0
        for (t = 1; t <= nq; ++t) {
          q = g[key, t]; rr = r + pr[q] + 0.05e-3
          ex = px[q] - x; ey = py[q] - y; ez = pz[q] - z
          if (ex * ex + ey * ey + ez * ez < rr * rr) { ok = 0; break }
        }
      }
      if (!ok) continue
      ++np; px[np] = x; py[np] = y; pz[np] = z; pr[np] = r
      key = cz * 1000000 + cy * 1000 + cx
      g[key, ++gn[key]] = np
      placed = 1
    }
    if (!placed) { print "drum-fill.awk: could not insert all particles into the drum" > "/dev/stderr"; exit 1 }
  }
  printf "bionicwear bench drum fill: %d spheres, seed %d, fill height z <= %.4f m\n\n", np, SEED, ztop
  printf "%d atoms\n2 atom types\n\n", np
  printf "-0.135 0.135 xlo xhi\n-0.052 0.052 ylo yhi\n-0.135 0.135 zlo zhi\n\nAtoms\n\n"
  for (i = 1; i <= np; ++i) printf "%d 1 %.6e %g %.9e %.9e %.9e\n", i, 2 * pr[i], RHO, px[i], py[i], pz[i]
}
