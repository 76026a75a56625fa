#pragma once
// ContactForces: the force evaluation of a step.
//
//  1. pair forces: each thread finds the touching entries of its share
//     of the pair list (a short loop over every entry: distance only), then
//     evaluates the contact law on those alone, their forces and torques
//     packed in entry order (PairOut);
//  2. the touching pairs indexed by their second particle (the reverse
//     touch index, ascending first particle);
//  3. gather: each particle's force is its gravity and body force, then its
//     own pairs, then its reverse pairs (ascending index), then its wall
//     contacts (WallContacts::resolve) -- a fixed order, so that results
//     do not depend on the thread count or on when the list is rebuilt;
//     with `kick` the second half kick of velocity Verlet follows;
//  4. the wear records are booked in particle order (WearBook).
// Each thread has one range of particles for all loops of a step (the
// drift included), weighed by the last step's contacts and by the
// threads' measured speeds; the ranges never change a result.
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
  /// The threads' particle ranges at the last evaluation (thread t had
  /// [b[t], b[t + 1])); empty on one thread.
  const std::vector<size_t>& thread_bounds() const { return bounds_; }
  size_t memory_bytes() const;

 private:
  struct PairOut {
    Vec3 f, ti, tj;  ///< force on i; torques on i and on j
  };
  struct Touch {
    uint32_t i, k;  ///< first particle, entry
  };
  /// A thread's particles [lo, hi) of the pair loop and the gather.
  struct Share {
    size_t lo, hi;
  };
  void prepare(size_t n, int nt);
  Share weigh_shares(int tid, int nth, const ForceContext& c);
  static void adapt_split(std::vector<double>& split, std::vector<double>& time, int nth);
  int64_t find_touching(const Share& sh, const ForceContext& c, std::vector<Touch>& my_touch);
  void pair_forces(const ForceContext& c, const std::vector<Touch>& my_touch, PairOut* out, uint32_t* out_j);
  static size_t pair_forces_x2(const ForceContext& c, const std::vector<Touch>& my_touch, PairOut* out,
                               uint32_t* out_j);
  void place_slots(int tid, int nt, const Share& sh);
  void build_reverse_touch(size_t n, const uint32_t* slot_j, size_t nslots);
  int gather(const Share& sh, bool kick, const PairOut* outp, const ForceContext& c, std::vector<WearRecord>& rec,
             int64_t& my_walls);

  /// First slot of each particle's own touching pairs in the packed
  /// results (n + 1 entries: particle i's are own_first_[i] ..
  /// own_first_[i + 1]).  Packing keeps the gather's reads in a small
  /// array (a chute touches ~1 in 8 of its listed pairs).
  std::vector<uint32_t> own_first_;
  /// Reverse touch index: the slots whose second particle is j are
  /// rev_slot_[rev_first_[j] .. rev_first_[j + 1]), ascending first particle.
  std::vector<uint32_t> rev_first_, rev_slot_;
  /// The blocks' cost prefix, from the last step's touching pairs
  /// (own_first_) and wall contacts: a balance hint for the threads'
  /// shares only (stale after a re-sort until the next step; never changes
  /// a result).
  std::vector<double> cost_;
  /// Split points of the cost among the threads (cumulative fractions,
  /// nt + 1), learned from the threads' measured times: a thread on a
  /// slower (or shared) core gets a smaller share.  Like the costs they
  /// only balance the threads, never change a result.
  std::vector<double> split_;
  std::vector<double> time_;    ///< each thread's seconds in the two loops at the last step
  std::vector<size_t> bounds_;  ///< the threads' particle ranges (thread_bounds)
  std::vector<PairOut> out_;                      ///< the slots, in entry order (threads in order)
  std::vector<uint32_t> out_j_;                   ///< their second particles
  std::vector<std::vector<Touch>> thread_touch_;  ///< each thread's touching entries
  std::vector<size_t> out_base_;                  ///< each thread's first slot in out_
  WearBook wear_;
};

}  // namespace bionicwear::dem
