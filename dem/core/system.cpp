#include "dem/core/system.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "dem/core/blowup.hpp"
#include "util/error.hpp"

namespace bionicwear::dem {

System::System(MaterialTable materials, SimParams params) : mats_(std::move(materials)), params_(params) {
  mats_.finalize();
  require(params_.dt > 0 && std::isfinite(params_.dt), "time.dt", params_.dt, "must be > 0 (s)");
  if (params_.periodic_axis >= 0) {
    require(params_.periodic_axis <= 2, "periodic.axis", params_.periodic_axis, "must be x, y or z");
    require(params_.periodic_hi > params_.periodic_lo, "periodic.max", params_.periodic_hi,
            "must exceed periodic.min");
  }
  require(params_.merge_angle_deg >= 0 && params_.merge_angle_deg < 90, "walls.merge_angle_deg",
          params_.merge_angle_deg, "must lie in [0, 90)");
  require(params_.max_overlap_fraction > 0, "blowup.max_overlap_fraction", params_.max_overlap_fraction,
          "must be > 0");
  require(params_.max_speed > 0, "blowup.max_speed", params_.max_speed, "must be > 0 (m/s)");
}

int System::add_wall(Wall w) {
  require(w.material() >= 0 && w.material() < mats_.size(), "walls." + w.name() + ".material", w.material(),
          "unknown material");
  walls_.push_back(std::move(w));
  walls_.back().set_time(time_);
  need_rebuild_ = true;
  wall_contacts_.bins_reach = 0;  // bins of the new wall are built at the next rebuild
  return static_cast<int>(walls_.size() - 1);
}

size_t System::add_particle(const ParticleInit& p) {
  require(p.radius > 0 && std::isfinite(p.radius), "particle.radius", p.radius, "must be > 0 (m)");
  require(p.material >= 0 && p.material < mats_.size(), "particle.material", p.material, "unknown material");
  const Material& M = mats_[p.material];
  const double m = M.density_kg_m3 * 4.0 / 3.0 * M_PI * p.radius * p.radius * p.radius;
  particles_.add(p, m, params_.gravity * m + p.body_force, next_id_++);
  pairs_.x0.push_back(p.position);
  wall_contacts_.add_particle(p.position);
  const size_t n = particles_.size();
  std::vector<uint32_t>& nb_start = pairs_.nb_start;
  // Keep the pair history valid for the next rebuild: the new particle gets
  // an empty list (otherwise the size mismatch dropped every tangential
  // spring each time a factory inserted particles).
  if (nb_start.size() == n) nb_start.push_back(nb_start.back());
  // While the lists are otherwise valid, the particle is listed at the end
  // of the next step without a rebuild (list_new_particles), at a reference
  // position that puts its displacement at the common shift; a particle
  // larger than any at the last rebuild needs new cells and wall bins.
  if (need_rebuild_ || nb_start.size() != n + 1 || p.radius > pairs_.list_rmax)
    need_rebuild_ = true;
  else
    pairs_.x0.back() = p.position - pairs_.shift_u;
  return n - 1;
}

void System::reserve(size_t n) {
  particles_.reserve(n);
  pairs_.x0.reserve(n);
  wall_contacts_.reserve(n);
}

double System::max_radius() const { return particles_.max_radius(); }

double System::kinetic_energy() const { return particles_.kinetic_energy(); }

int System::add_plane_sensor(const Vec3& p, const Vec3& n) { return sensors_.add(p, n); }

// ---------------------------------------------------------------------------
// Removal (stable) with history remap.
void System::remove_particles(const std::vector<char>& remove) {
  const size_t n = size();
  std::vector<uint32_t> new2old;
  new2old.reserve(n);
  for (size_t i = 0; i < n; ++i)
    if (!remove[i]) new2old.push_back(static_cast<uint32_t>(i));
  if (new2old.size() == n) return;
  // With valid lists the remaining particles keep them (dropping a particle
  // leaves every other pair's bound intact): translated, no rebuild.
  const PairList& L = pairs_;
  const WallContacts& W = wall_contacts_;
  const bool keep = !need_rebuild_ && L.listed_n == n && L.nb_start.size() == n + 1 && W.wc_start.size() == n + 1 &&
                    L.nb_touch.size() == L.nb_j.size() && W.wrap.size() == n;
  std::vector<uint32_t> old2new(n, UINT32_MAX);
  for (size_t k = 0; k < new2old.size(); ++k) old2new[new2old[k]] = static_cast<uint32_t>(k);
  particles_.compact(new2old);
  wall_contacts_.compact(new2old);
  pairs_.remove(new2old, old2new);
  if (!keep) {
    need_rebuild_ = true;
    return;
  }
  const size_t m = new2old.size();
  wall_contacts_.compact_candidates(new2old);
  pairs_.listed_n = m;
}

// Spatial re-sort: particle k of the new order is new2old[k] of the old.
void System::permute(const std::vector<uint32_t>& new2old) {
  const size_t n = size();
  std::vector<uint32_t> old2new(n);
  for (size_t k = 0; k < n; ++k) old2new[new2old[k]] = static_cast<uint32_t>(k);
  particles_.permute(new2old);
  wall_contacts_.permute(new2old);
  pairs_.permute(new2old, old2new);
}

// ---------------------------------------------------------------------------
// Lists.
void System::rebuild(bool reorder, bool walls) {
  if (reorder && !walls) throw std::logic_error("System::rebuild: a re-sort needs the wall candidates rebuilt");
  const size_t n = size();
  WallContacts& W = wall_contacts_;
  if (W.wc_start.size() != n + 1) walls = true;  // particles added since the last refresh have none
  const double rmax = std::max(max_radius(), 1e-12);
  if (pairs_.skin <= 0 && (params_.skin > 0 || n > 0)) pairs_.skin = params_.skin > 0 ? params_.skin : 0.4 * rmax;
  if (W.skin <= 0) W.skin = params_.wall_skin > 0 ? params_.wall_skin : pairs_.skin;
  // Triangle bins sized for the largest query reach; rebuilt when a larger
  // particle arrives (a factory starts from an empty system).
  if (rmax + W.skin > W.bins_reach) {
    W.bins_reach = rmax + W.skin;
    for (auto& w : walls_) w.build_bins(W.bins_reach);
  }
  // The re-sort depends only on the positions and radii (not on the skin,
  // so that the skin stays a speed setting: results are the same to the
  // last bit for any skin).
  if (reorder && size() > 1) permute(spatial_order(particles_.x, rmax));
  pairs_.build(particles_, params_, rmax);
  if (walls) W.refresh(particles_, walls_, params_);
  need_rebuild_ = false;
}

// A particle added since the last list build has its reference position x0
// at its insertion position less the common shift.  The pair bound (a pair
// not listed was at least skin apart in the reference positions; distances
// change by at most 2 max |x - x0 - u|) then holds for it as for the others
// if every particle within r_i + r_j + skin of it in the reference
// positions is listed with it.  It has the largest index, so its pairs go
// to the end of the other particles' (ascending) lists: the lists, and with
// them the force sums, are what a rebuild would give, less pairs that do
// not touch.
void System::list_new_particles(bool walls) {
  const size_t n = size(), n0 = pairs_.listed_n;
  if (n0 >= n) return;
  pairs_.insert_new(particles_, params_, n0);
  // the candidates cover particles 0 .. n0-1 (wc_start has n0 + 1 entries)
  if (walls) wall_contacts_.insert_new(particles_, walls_, params_, n0);
  pairs_.listed_n = n;
}

std::vector<std::pair<uint32_t, uint32_t>> System::neighbor_pairs() {
  if (need_rebuild_) rebuild();
  else if (pairs_.listed_n < size()) list_new_particles(true);
  return pairs_.pairs();
}

// ---------------------------------------------------------------------------
// Stepping.
int System::compute_forces(bool kick) {
  const ForceContext c{particles_, pairs_, wall_contacts_, walls_, mats_, params_};
  return forces_.compute(kick, c, totals_);
}

void System::check_blowup() const { dem::check_blowup(particles_, params_, time_, step_); }

void System::advance_time(double wall_speed) {
  const double dt = params_.dt;
  time_ += dt;
  ++step_;
  bool wall_moving = false;
  for (auto& w : walls_) {
    w.set_time(time_);
    wall_moving |= w.moving_now();
  }
  if (wall_moving) wall_contacts_.travel += wall_speed * dt;
}

void System::update_lists(const DriftBounds& b, size_t n) {
  const Vec3 u = pairs_.shift_u;
  const bool reorder = params_.reorder_every > 0 && step_ % params_.reorder_every == 0;
  if (n > 0) pairs_.shift_u = Vec3{0.5 * (b.lo.x + b.hi.x), 0.5 * (b.lo.y + b.hi.y), 0.5 * (b.lo.z + b.hi.z)};
  // A pair not in the list was at least skin apart (surface to surface)
  // and its distance has shrunk by at most |dx_i - dx_j| <= 2 max |dx - u|;
  // a triangle not among a particle's candidates was at least the wall skin away
  // and has come closer by at most |x - xw0| + the wall's travel.
  const bool full = reorder || need_rebuild_;
  const bool pairs = full || 2 * std::sqrt(b.maxd2) > pairs_.skin;
  const bool walls = full || std::sqrt(b.maxw2) + wall_contacts_.travel > wall_contacts_.skin;
  // Only the particles that moved most are relisted, unless so many did
  // that a rebuild is cheaper (relist_movers).
  bool relisted = false;
  if (pairs && !full && params_.relist_above > 0) {
    if (pairs_.listed_n < n) list_new_particles(!walls);
    relisted = pairs_.relist_movers(particles_, params_, u, params_.relist_above * 0.5 * pairs_.skin);
  }
  if (relisted) {
    if (walls) wall_contacts_.refresh(particles_, walls_, params_);
  } else if (pairs) {
    rebuild(reorder, walls);
  } else {
    if (pairs_.listed_n < n) list_new_particles(!walls);
    if (walls) wall_contacts_.refresh(particles_, walls_, params_);
  }
}

void System::run_steps(int64_t nsteps) {
  if (!forces_valid_) {
    for (auto& w : walls_) w.set_time(time_);
    rebuild();
    if (compute_forces(false)) check_blowup();
    forces_valid_ = true;
  }
  double wall_speed = 0;
  for (const auto& w : walls_) wall_speed = std::max(wall_speed, w.max_point_speed());
  for (int64_t s = 0; s < nsteps; ++s) {
    const size_t n = size();
    const DriftBounds b = kick_and_drift(particles_, pairs_.x0, wall_contacts_.xw0, wall_contacts_.wrap,
                                         pairs_.shift_u, sensors_, params_, forces_.thread_bounds());
    advance_time(wall_speed);
    if (b.bad) check_blowup();
    update_lists(b, n);
    if (compute_forces(true)) check_blowup();
  }
}

size_t System::memory_bytes() const {
  return particles_.memory_bytes() + pairs_.memory_bytes() + wall_contacts_.memory_bytes() + forces_.memory_bytes();
}

}  // namespace bionicwear::dem
