#include "dem/core/wear_book.hpp"

namespace bionicwear::dem {

void WearBook::clear(int nt) {
  if (thread_rec.size() < static_cast<size_t>(nt)) thread_rec.resize(static_cast<size_t>(nt));
  for (auto& v : thread_rec) v.clear();
}

void WearBook::book(int nt, std::vector<Wall>& walls, StepTotals& totals) const {
  for (int t = 0; t < nt; ++t) {
    for (const WearRecord& R : thread_rec[static_cast<size_t>(t)]) {
      TriangleWear& W = walls[R.wall].wear;
      W.archard_m3[R.tri] += R.archard;
      W.cutting_j[R.tri] += R.ec;
      W.deformation_j[R.tri] += R.ed;
      W.impulse_n_ns[R.tri] += R.in;
      W.impulse_t_ns[R.tri] += R.it;
      W.contacts[R.tri] += R.count;
      totals.fn += R.fn;
      totals.ft += R.ft;
    }
  }
}

}  // namespace bionicwear::dem
