#include "dem/engine/runner.hpp"

#include <algorithm>

namespace bionicwear::dem {

bool SinkRule::removes(const Vec3& x) const {
  switch (kind) {
    case Kind::inside_box:
    case Kind::outside_box: {
      bool in = true;
      for (int a = 0; a < 3; ++a) in &= x[a] >= lo[a] && x[a] <= hi[a];
      return in == (kind == Kind::inside_box);
    }
    case Kind::beyond_plane: return dot(x - point, normal) > offset;
    case Kind::below: return x.z < height;
  }
  return false;
}

Runner::Runner(SystemSetup setup) : sys_(std::move(setup.materials), setup.params) {
  if (setup.seed) sys_.rng().seed(*setup.seed);
  for (auto& w : setup.walls) sys_.add_wall(std::move(w));
  if (setup.reserve > 0) sys_.reserve(setup.reserve);
  for (const auto& p : setup.particles) sys_.add_particle(p);
  for (const auto& s : setup.sensors) sys_.add_plane_sensor(s.point, s.normal);
}

size_t Runner::add_factory(FactorySetup setup, FeedSchedule schedule) {
  factories_.push_back({ParticleFactory(std::move(setup)), schedule});
  return factories_.size() - 1;
}

void Runner::set_sinks(std::vector<SinkRule> rules, int64_t every_steps) {
  sinks_ = std::move(rules);
  sink_every_ = std::max<int64_t>(1, every_steps);
}

void Runner::feed_before(int64_t steps) {
  const double dt = sys_.params().dt;
  if (sys_.step_count() == 0)
    for (auto& [f, s] : factories_)
      if (s.when == FeedSchedule::When::cadence && s.start_s <= 0 && s.stop_s > 0)
        f.feed(sys_, static_cast<double>(s.every_steps) * dt, 0);
  for (auto& [f, s] : factories_)
    if (s.when == FeedSchedule::When::chunk_start &&
        !f.feed(sys_, static_cast<double>(steps) * dt, sys_.time() + static_cast<double>(steps) * dt))
      ++counters_.feed_shortfalls;
}

void Runner::feed_after() {
  const int64_t k = sys_.step_count();
  const double t = sys_.time(), dt = sys_.params().dt;
  for (auto& [f, s] : factories_)
    if (s.when == FeedSchedule::When::cadence && k % s.every_steps == 0 && t >= s.start_s && t < s.stop_s)
      f.feed(sys_, static_cast<double>(s.every_steps) * dt, t);
}

void Runner::apply_sinks() {
  if (sinks_.empty() || sys_.step_count() % sink_every_ != 0) return;
  std::vector<char> remove(sys_.size(), 0);
  int64_t n = 0;
  for (size_t i = 0; i < sys_.size(); ++i)
    if (std::any_of(sinks_.begin(), sinks_.end(), [&](const SinkRule& s) { return s.removes(sys_.position(i)); })) {
      remove[i] = 1;
      ++n;
    }
  if (n == 0) return;
  sys_.remove_particles(remove);
  counters_.removed += n;
}

void Runner::run(const LoopHooks& hooks) {
  for (;;) {
    const int64_t n = hooks.next_chunk(sys_);
    if (n <= 0) break;
    feed_before(n);
    counters_.particle_steps += static_cast<double>(sys_.size()) * static_cast<double>(n);
    sys_.run_steps(n);
    counters_.steps += n;
    ++counters_.chunks;
    counters_.max_particles = std::max(counters_.max_particles, sys_.size());
    feed_after();
    apply_sinks();
    if (hooks.after_chunk) hooks.after_chunk(*this);
    if (hooks.progress) hooks.progress(*this);
  }
}

std::function<int64_t(const System&)> fixed_chunks(int64_t steps, int64_t total) {
  return [steps, total, done = int64_t{0}](const System&) mutable {
    const int64_t n = std::min(steps, total - done);
    done += std::max<int64_t>(n, 0);
    return n;
  };
}

double sum_of(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s;
}

}  // namespace bionicwear::dem
