#pragma once
// ContactForces: the force evaluation of a step.
//
//  1. pair forces: each thread evaluates the contact law on its share of
//     the pair list's entries, the touching pairs' forces and torques
//     packed in entry order (PairOut);
//  2. gather: each particle's force is its gravity and body force, then its
//     own pairs, then its reverse pairs (ascending index), then its wall
//     contacts (WallContacts::resolve) -- a fixed order, so that results
//     do not depend on the thread count or on when the list is rebuilt;
//     with `kick` the second half kick of velocity Verlet follows;
//  3. the wear records are booked in particle order (WearBook).
// The threads' shares are weighed by the last step's contacts; they never
// change a result.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "dem/contact/material.hpp"
#include "dem/core/pair_list.hpp"
#include "dem/core/particles.hpp"
#include "dem/core/sim_params.hpp"
#include "dem/core/wall_contacts.hpp"
#include "dem/core/wear_book.hpp"
#include "dem/walls/wall.hpp"

namespace bionicwear::dem {

/// The parts a force evaluation reads and writes.
struct ForceContext {
  Particles& P;
  PairList& pairs;
  WallContacts& wc;
  std::vector<Wall>& walls;
  const MaterialTable& mats;
  const SimParams& prm;
};

class ContactForces {
 public:
  /// Forces at the current positions; with `kick` also the second half
  /// kick.  Sets `totals`; returns nonzero when a particle was flagged
  /// (blow-up).
  int compute(bool kick, const ForceContext& c, StepTotals& totals);
  size_t memory_bytes() const;

 private:
  struct PairOut {
    Vec3 f, ti, tj;  ///< force on i; torques on i and on j
  };
  /// A thread's particles [lo1, hi1) of the pair loop and [lo2, hi2) of the gather.
  struct Share {
    size_t lo1, hi1, lo2, hi2;
  };
  void prepare(size_t n, size_t np, int nt);
  Share weigh_shares(int tid, int nth, const ForceContext& c);
  int64_t pair_forces(const Share& sh, bool several, const ForceContext& c, std::vector<PairOut>& my_out,
                      std::vector<uint32_t>& my_k);
  void pack_slots(int tid, int nt, const std::vector<PairOut>& my_out, const std::vector<uint32_t>& my_k);
  int gather(const Share& sh, bool kick, const PairOut* outp, const ForceContext& c, std::vector<WearRecord>& rec,
             int64_t& my_walls);

  /// Slot of each touching entry in the packed results (valid where
  /// nb_touch is set).  Packing keeps the gather's reads in a small array
  /// (a chute touches ~1 in 8 of its listed pairs).
  std::vector<uint32_t> nb_out_;
  /// Touching pairs of each particle at the last step and the blocks' cost
  /// prefixes built from them: a balance hint for the threads' shares only
  /// (stale after a re-sort until the next step; never changes a result).
  std::vector<uint16_t> touch_n_;
  std::vector<double> cost1_, cost2_;
  std::vector<PairOut> out_;                         ///< all threads' slots (several threads)
  std::vector<std::vector<PairOut>> thread_out_;     ///< each thread's slots
  std::vector<std::vector<uint32_t>> thread_out_k_;  ///< the entries they belong to
  std::vector<size_t> out_base_;                     ///< each thread's first slot in out_
  WearBook wear_;
};

}  // namespace bionicwear::dem
