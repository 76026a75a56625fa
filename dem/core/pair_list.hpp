#pragma once
// PairList: the particle-particle neighbour list (half Verlet list, i < j,
// CSR) with the tangential history and the touch flags stored beside its
// entries, and the cell grid that builds it.  The list holds every pair
// within r_i + r_j + skin in the reference positions x0; it stays valid
// while 2 max_i |x_i - x0_i - u| < skin for the common shift u (docs/dem.md
// "Neighbour list").  Besides a full build it lists new particles without a
// rebuild (insert_new) and relists only the particles that moved most
// (relist_movers); every list stays sorted, so the force sums are those of
// a full build.
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "dem/core/particles.hpp"
#include "dem/core/sim_params.hpp"
#include "dem/core/vec3.hpp"

namespace bionicwear::dem {

struct PairList {
  // --- the list (CSR, half) ---------------------------------------------
  /// Particle i's partners are nb_j[nb_start[i] .. nb_start[i + 1]), ascending, > i.
  std::vector<uint32_t> nb_start, nb_j;
  std::vector<Vec3> nb_xi;        ///< tangential history of each entry (for the lower index) [m]
  std::vector<uint8_t> nb_touch;  ///< entry touching at the last step
  std::vector<Vec3> x0;  ///< reference positions of the list (one per particle)
  /// Estimate of the common displacement of the particles since the list
  /// build (centre of the last step's displacement box).  The list stays
  /// valid while 2 max_i |x_i - x0_i - shift_u| < skin: pair distances
  /// change by relative displacements only, so a stream moving as a whole
  /// needs fewer rebuilds than the bound 2 max |x_i - x0_i|.
  Vec3 shift_u{};
  /// Particles 0 .. listed_n-1 are listed; those added after (a factory)
  /// are listed at the end of the next step.
  size_t listed_n = 0;
  double list_rmax = 0;  ///< largest radius at the last build (cells, bins, periodic check)
  double skin = 0;       ///< [m]; 0 until the first build sets it

  // --- statistics ---------------------------------------------------------
  int64_t rebuilds = 0;  ///< full builds
  int64_t inserts = 0;   ///< insertions listed without a rebuild
  int64_t relists = 0;   ///< partial updates (relist_movers)
  int64_t relisted = 0;  ///< particles relisted in them

  // --- cell grid of the pair search (scratch) -------------------------------
  struct CellGrid {
    int dims[3] = {1, 1, 1};
    double h[3] = {1, 1, 1};
    Vec3 lo;
  };
  struct PackedParticle {
    Vec3 x;
    double r;
  };
  CellGrid grid;
  std::vector<uint32_t> cell_start, cell_items, cell_of;
  std::vector<PackedParticle> packed;           ///< positions and radii in cell order
  std::vector<std::vector<uint32_t>> thread_nb;  ///< each thread's entries of a build

  /// Full build from the current positions (largest radius `rmax`); the
  /// history of pairs listed before is kept (same indices).  Sets x0 = x.
  void build(const Particles& P, const SimParams& prm, double rmax);
  /// Lists particles n0 .. size-1, added since the last build, by their
  /// reference positions (docs/dem.md "Inserting and removing without a
  /// rebuild").
  void insert_new(const Particles& P, const SimParams& prm, size_t n0);
  /// Relists the particles displaced by more than `limit` from their
  /// reference positions (less the common shift `u` the bound was checked
  /// with): new references x0 = x - u, their pairs found again by reference
  /// distance, the other pairs kept.  Returns false, changing nothing, when
  /// so many moved that a rebuild is cheaper.
  bool relist_movers(const Particles& P, const SimParams& prm, const Vec3& u, double limit);
  /// Keeps the particles new2old (ascending) and the entries between them.
  void remove(const std::vector<uint32_t>& new2old, const std::vector<uint32_t>& old2new);
  /// Re-sort: particle k becomes old particle new2old[k]; the history is
  /// carried (negated for a pair whose order flips).
  void permute(const std::vector<uint32_t>& new2old, const std::vector<uint32_t>& old2new);
  /// Every listed pair (i, j), i < j.
  std::vector<std::pair<uint32_t, uint32_t>> pairs() const;
  size_t memory_bytes() const;

 private:
  /// Cell grid over `pos` (radii `r`, largest `rmax`): cells, packed copy.
  void bin_cells(const std::vector<Vec3>& pos, const std::vector<double>& r, double rmax, const SimParams& prm);
  /// Appends (sorted) the particles j >= jfrom, j != self, within
  /// r + r_j + skin of position xp in the binned positions; returns their number.
  uint32_t scan_cells(const Vec3& xp, double r, double rmax, size_t jfrom, std::vector<uint32_t>& out,
                      const Periodic& per, size_t self = SIZE_MAX) const;
  int cell_coord(double x, int k, const Periodic& per) const;
};

}  // namespace bionicwear::dem
