# ASCII STL of the `bionicwear bench` drum (dem/cases/bench.cpp:
# make_cylinder({0,-L/2,0}, {0,1,0}, R, L, SEG, L, caps, inside)): axis y,
# base at y = -L/2, SEG facets around, mantle one facet long, end caps as
# triangle fans about the axis, normals pointing into the drum.
#   awk -v R=0.13 -v L=0.1 -v SEG=64 -f drum-stl.awk > drum.stl
function vx(i) { return -R * sin(2 * PI * (i % SEG) / SEG) }
function vz(i) { return -R * cos(2 * PI * (i % SEG) / SEG) }
function facet(x1, y1, z1, x2, y2, z2, x3, y3, z3,   ux, uy, uz, wx, wy, wz, nx, ny, nz, n) {
  ux = x2 - x1; uy = y2 - y1; uz = z2 - z1
  wx = x3 - x1; wy = y3 - y1; wz = z3 - z1
  nx = uy * wz - uz * wy; ny = uz * wx - ux * wz; nz = ux * wy - uy * wx
  n = sqrt(nx * nx + ny * ny + nz * nz)
  printf " facet normal %.9e %.9e %.9e\n  outer loop\n", nx / n, ny / n, nz / n
  printf "   vertex %.9e %.9e %.9e\n", x1, y1, z1
  printf "   vertex %.9e %.9e %.9e\n", x2, y2, z2
  printf "   vertex %.9e %.9e %.9e\n", x3, y3, z3
  printf "  endloop\n endfacet\n"
}
BEGIN {
  if (R == "") R = 0.13
  if (L == "") L = 0.1
  if (SEG == "") SEG = 64
  PI = atan2(0, -1)
  y0 = -L / 2; y1 = L / 2
  print "solid drum"
  for (i = 0; i < SEG; ++i) {
    # a = (i, y0), b = (i+1, y0), c = (i+1, y1), d = (i, y1); inside: (a,d,c), (a,c,b)
    facet(vx(i), y0, vz(i), vx(i), y1, vz(i), vx(i + 1), y1, vz(i + 1))
    facet(vx(i), y0, vz(i), vx(i + 1), y1, vz(i + 1), vx(i + 1), y0, vz(i + 1))
  }
  for (i = 0; i < SEG; ++i) {
    facet(0, y0, 0, vx(i), y0, vz(i), vx(i + 1), y0, vz(i + 1))
    facet(0, y1, 0, vx(i + 1), y1, vz(i + 1), vx(i), y1, vz(i))
  }
  print "endsolid drum"
}
