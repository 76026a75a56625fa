// Checkpoint of a System (binary, native endianness, versioned): the
// particles, the wall slots, the pair history of the touching pairs, the
// walls' wear and the sensors' sums (binary_io.hpp).
#include <istream>
#include <ostream>
#include <sstream>
#include <string>

#include <fmt/format.h>

#include "dem/core/binary_io.hpp"
#include "dem/core/system.hpp"
#include "util/error.hpp"

namespace bionicwear::dem {

namespace {
constexpr uint64_t kMagic = 0x42574445'4d434b32ULL;  // "BWDEMCK2" (8 wall slots per particle)
using bin::check_count;
using bin::get;
using bin::getv;
using bin::put;
using bin::putv;
}  // namespace

void System::save(std::ostream& o) const {
  const Particles& P = particles_;
  const PairList& L = pairs_;
  const WallContacts& W = wall_contacts_;
  put(o, kMagic);
  put(o, time_);
  put(o, step_);
  put(o, next_id_);
  put(o, pairs_.skin);
  put(o, forces_valid_);
  std::ostringstream rs;
  rs << rng_;
  const std::string rstr = rs.str();
  put<uint64_t>(o, rstr.size());
  o.write(rstr.data(), static_cast<std::streamsize>(rstr.size()));
  putv(o, P.x); putv(o, P.v); putv(o, P.w); putv(o, P.f); putv(o, P.t); putv(o, P.bf);
  putv(o, P.r); putv(o, P.m); putv(o, P.inv_m); putv(o, P.inv_i); putv(o, P.mat); putv(o, P.id); putv(o, P.flags);
  putv(o, W.slots); putv(o, W.ns);
  // pair history (only pairs in contact carry history)
  std::vector<uint32_t> pi, pj;
  std::vector<Vec3> px;
  for (size_t i = 0; i + 1 < L.nb_start.size(); ++i)
    for (uint32_t k = L.nb_start[i]; k < L.nb_start[i + 1]; ++k)
      if (L.nb_touch[k] || !(L.nb_xi[k] == Vec3{})) {
        pi.push_back(static_cast<uint32_t>(i));
        pj.push_back(L.nb_j[k]);
        px.push_back(L.nb_xi[k]);
      }
  putv(o, pi); putv(o, pj); putv(o, px);
  put<uint64_t>(o, walls_.size());
  for (const auto& w : walls_) {
    putv(o, w.wear.archard_m3); putv(o, w.wear.cutting_j); putv(o, w.wear.deformation_j);
    putv(o, w.wear.impulse_n_ns); putv(o, w.wear.impulse_t_ns); putv(o, w.wear.contacts);
  }
  putv(o, sensors_.fixed);
  putv(o, sensors_.count);
}

void System::load(std::istream& in) {
  Particles& P = particles_;
  PairList& L = pairs_;
  WallContacts& W = wall_contacts_;
  uint64_t magic = 0;
  get(in, magic);
  if (magic != kMagic) throw InputError("checkpoint: not a bionicwear DEM checkpoint (bad magic)");
  get(in, time_);
  get(in, step_);
  get(in, next_id_);
  get(in, pairs_.skin);
  get(in, forces_valid_);
  uint64_t rn = 0;
  get(in, rn);
  // the text form of an mt19937_64 is 313 decimal numbers (< 7 kB)
  if (rn > 16384) throw InputError(fmt::format("checkpoint: corrupt random-state length {} (at most 16384)", rn));
  check_count(in, rn, 1, "random-state");
  std::string rstr(rn, '\0');
  in.read(rstr.data(), static_cast<std::streamsize>(rn));
  if (!in) throw InputError("checkpoint: truncated file");
  std::istringstream rs(rstr);
  rs >> rng_;
  if (!rs) throw InputError("checkpoint: corrupt random-number state");
  getv(in, P.x, "particle"); getv(in, P.v); getv(in, P.w); getv(in, P.f); getv(in, P.t); getv(in, P.bf);
  getv(in, P.r); getv(in, P.m); getv(in, P.inv_m); getv(in, P.inv_i); getv(in, P.mat); getv(in, P.id); getv(in, P.flags);
  getv(in, W.slots, "wall-slot"); getv(in, W.ns);
  std::vector<uint32_t> pi, pj;
  std::vector<Vec3> px;
  getv(in, pi, "pair"); getv(in, pj, "pair"); getv(in, px, "pair");
  uint64_t nw = 0;
  get(in, nw);
  if (nw != walls_.size()) throw InputError(fmt::format("checkpoint: has {} walls, scenario {}", nw, walls_.size()));
  for (auto& w : walls_) {
    getv(in, w.wear.archard_m3); getv(in, w.wear.cutting_j); getv(in, w.wear.deformation_j);
    getv(in, w.wear.impulse_n_ns); getv(in, w.wear.impulse_t_ns); getv(in, w.wear.contacts);
    const size_t nt = w.num_triangles();
    if (w.wear.archard_m3.size() != nt || w.wear.cutting_j.size() != nt || w.wear.deformation_j.size() != nt ||
        w.wear.impulse_n_ns.size() != nt || w.wear.impulse_t_ns.size() != nt || w.wear.contacts.size() != nt)
      throw InputError("checkpoint: wall '" + w.name() + "' triangle count differs from the scenario");
  }
  getv(in, sensors_.fixed);
  getv(in, sensors_.count);
  if (sensors_.fixed.size() != sensors_.point.size() || sensors_.count.size() != sensors_.point.size())
    throw InputError(fmt::format("checkpoint: has {} sensors, scenario {}", sensors_.fixed.size(), sensors_.point.size()));
  const size_t n = P.x.size();
  // Every per-particle array has n entries and every index points inside
  // what it indexes: a corrupt file is refused here, never dereferenced.
  for (size_t len : {P.v.size(), P.w.size(), P.f.size(), P.t.size(), P.bf.size(), P.r.size(), P.m.size(), P.inv_m.size(),
                     P.inv_i.size(), P.mat.size(), P.id.size(), P.flags.size(), W.ns.size()})
    if (len != n) throw InputError(fmt::format("checkpoint: corrupt particle arrays ({} entries beside {})", len, n));
  if (W.slots.size() != n * kMaxWallContacts)
    throw InputError(fmt::format("checkpoint: corrupt wall slots ({} for {} particles)", W.slots.size(), n));
  if (n >= UINT32_MAX) throw InputError(fmt::format("checkpoint: corrupt particle count {}", n));
  for (size_t i = 0; i < n; ++i) {
    if (P.mat[i] < 0 || P.mat[i] >= mats_.size())
      throw InputError(fmt::format("checkpoint: particle {} has material {} (scenario has {})", i, P.mat[i], mats_.size()));
    if (W.ns[i] > kMaxWallContacts) throw InputError(fmt::format("checkpoint: particle {} has {} wall slots", i, W.ns[i]));
    for (int s = 0; s < W.ns[i]; ++s) {
      const WallSlot& ws = W.slots[i * kMaxWallContacts + static_cast<size_t>(s)];
      if (ws.wall >= walls_.size() || ws.tri >= walls_[ws.wall].num_triangles())
        throw InputError(fmt::format("checkpoint: particle {} touches wall {} triangle {}, not in the scenario", i,
                                     ws.wall, ws.tri));
    }
  }
  if (pj.size() != pi.size() || px.size() != pi.size())
    throw InputError("checkpoint: corrupt pair history (lengths differ)");
  for (size_t k = 0; k < pi.size(); ++k)
    if (pi[k] >= n || pj[k] >= n || (k > 0 && pi[k] < pi[k - 1]))
      throw InputError(fmt::format("checkpoint: corrupt pair history entry {} ({}, {}) for {} particles", k, pi[k],
                                   pj[k], n));
  L.x0 = P.x;
  W.xw0 = P.x;
  P.blowup.assign(n, 0);
  // Saved history becomes the "old list" imported by the next rebuild.
  L.nb_start.assign(n + 1, 0);
  for (uint32_t i : pi) ++L.nb_start[i + 1];
  for (size_t i = 0; i < n; ++i) L.nb_start[i + 1] += L.nb_start[i];
  L.nb_j = pj;
  L.nb_xi = px;
  L.nb_touch.assign(pj.size(), 1);
  for (auto& w : walls_) w.set_time(time_);
  need_rebuild_ = true;
  // Rebuild now so that the pair results exist; forces were saved.
  rebuild();
  // Pair touch flags must reflect contacts so stale pairs get cleared.
  std::fill(L.nb_touch.begin(), L.nb_touch.end(), 1);
}

}  // namespace bionicwear::dem
