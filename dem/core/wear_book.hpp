#pragma once
// WearBook: the wear increments of one force evaluation, collected per
// thread while the wall contacts are resolved (WearRecord, one per triangle
// share of a contact-step), then booked to the walls' triangles in particle
// order, so that the wear maps and the step totals are the same for any
// thread count.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "dem/walls/wall.hpp"

namespace bionicwear::dem {

/// A booked wear increment (one triangle's share of one contact-step).
struct WearRecord {
  uint32_t tri;
  uint16_t wall;
  float share;
  double archard, ec, ed, in, it, count;
  double fn, ft;  ///< the contact's normal / tangential force on its first record, 0 on the others
};

/// Per-step totals over all walls (for time series), summed in particle
/// order: the same for any thread count.
struct StepTotals {
  double fn = 0, ft = 0;  ///< sum of normal / tangential force magnitudes on walls [N]
  int64_t wall_contacts = 0;
  int64_t pair_contacts = 0;
};

struct WearBook {
  /// Each thread's records, in the order of its (contiguous, ordered) share of the particles.
  std::vector<std::vector<WearRecord>> thread_rec;
  /// Empties the records of `nt` threads (keeping their capacity).
  void clear(int nt);
  /// Adds every record to its triangle's wear and the contacts' forces to
  /// `totals`, thread 0's records first.
  void book(int nt, std::vector<Wall>& walls, StepTotals& totals) const;
};

}  // namespace bionicwear::dem
