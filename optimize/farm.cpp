#include "optimize/farm.hpp"

#ifndef OMPI_SKIP_MPICXX
#define OMPI_SKIP_MPICXX 1
#endif
#include <mpi.h>

#include <chrono>
#include <cstdlib>
#include <deque>
#include <future>
#include <thread>

#include <fmt/format.h>

namespace bionicwear::opt {
namespace {

constexpr int kTagTask = 1, kTagResult = 2, kTagStop = 3;

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

bool launched_by_mpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"})
    if (std::getenv(v)) return true;
  const char* f = std::getenv("BIONICWEAR_MPI");
  return f && std::string(f) == "1";
}

void send_string(const std::string& s, int dest, int tag) {
  MPI_Send(s.data(), static_cast<int>(s.size()), MPI_CHAR, dest, tag, MPI_COMM_WORLD);
}

std::string recv_string(int source, int tag, MPI_Status* st_out) {
  MPI_Status st;
  MPI_Probe(source, tag, MPI_COMM_WORLD, &st);
  int n = 0;
  MPI_Get_count(&st, MPI_CHAR, &n);
  std::string s(static_cast<std::size_t>(n), '\0');
  MPI_Recv(s.data(), n, MPI_CHAR, st.MPI_SOURCE, st.MPI_TAG, MPI_COMM_WORLD, &st);
  if (st_out) *st_out = st;
  return s;
}

}  // namespace

// ---------------------------------------------------------- MpiSession ----
MpiSession::MpiSession() {
  int inited = 0;
  MPI_Initialized(&inited);
  if (inited) {
    active_ = true;
  } else if (launched_by_mpi()) {
    int provided = 0;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
    active_ = owns_ = true;
  }
  if (active_) {
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
}

MpiSession::~MpiSession() {
  if (owns_) {
    int finalized = 0;
    MPI_Finalized(&finalized);
    if (!finalized) MPI_Finalize();
  }
}

void MpiSession::abort(int code) {
  if (active_ && size_ > 1) MPI_Abort(MPI_COMM_WORLD, code);
}

// -------------------------------------------------------------- tasks ----
nlohmann::json task_to_json(const Task& t) {
  return {{"x", t.c.x}, {"seed", t.seed}, {"replicate", t.replicate}, {"baseline", t.baseline}, {"key", t.key}};
}

Task task_from_json(const nlohmann::json& j) {
  Task t;
  t.c.x = j.at("x").get<std::map<std::string, double>>();
  t.seed = j.at("seed").get<std::uint64_t>();
  t.replicate = j.at("replicate").get<int>();
  t.baseline = j.at("baseline").get<bool>();
  t.key = j.at("key").get<std::string>();
  return t;
}

Evaluation evaluate_task(Evaluator& ev, const Task& t) {
  const auto t0 = Clock::now();
  Evaluation e;
  try {
    e = t.baseline ? ev.evaluate_baseline(t.seed, t.replicate) : ev.evaluate(t.c, t.seed, t.replicate);
    if (e.ok && !std::isfinite(e.objective)) {
      e.ok = false;
      e.error = "objective is not finite";
    }
  } catch (const std::exception& ex) {
    e = Evaluation{};
    e.ok = false;
    e.error = ex.what();
  } catch (...) {
    e = Evaluation{};
    e.ok = false;
    e.error = "unknown exception";
  }
  e.wall_s = seconds_since(t0);
  return e;
}

// --------------------------------------------------------------- Farm ----
Farm::Farm(Evaluator& ev, History& history, int ranks, FarmOptions opt)
    : ev_(ev), history_(history), ranks_(ranks), opt_(opt) {}

Farm::~Farm() {
  if (!stopped_) {
    try {
      stop();
    } catch (...) {
    }
  }
}

void Farm::stop() {
  if (stopped_) return;
  stopped_ = true;
  int inited = 0;
  MPI_Initialized(&inited);
  if (ranks_ > 1 && inited)
    for (int r = 1; r < ranks_; ++r) MPI_Send(nullptr, 0, MPI_CHAR, r, kTagStop, MPI_COMM_WORLD);
}

void Farm::serve() {
  stopped_ = true;  // workers never send stop
  for (;;) {
    MPI_Status st;
    // Polled: an idle worker (while rank 0 runs a baseline, or at the end of
    // a generation) sleeps instead of spinning a core in a blocking probe.
    for (int flag = 0; !flag;) {
      MPI_Iprobe(0, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
      if (!flag) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    if (st.MPI_TAG == kTagStop) {
      MPI_Recv(nullptr, 0, MPI_CHAR, 0, kTagStop, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      return;
    }
    const std::string msg = recv_string(0, kTagTask, nullptr);
    const nlohmann::json j = nlohmann::json::parse(msg);
    const Task t = task_from_json(j.at("task"));
    const Evaluation e = evaluate_task(ev_, t);
    nlohmann::json out{{"id", j.at("id")}, {"eval", to_json(e)}};
    send_string(out.dump(), 0, kTagResult);
  }
}

std::vector<Record> Farm::run(const std::vector<Task>& tasks,
                              const std::function<void(std::size_t, const Record&, bool)>& on_done) {
  const auto t_run = Clock::now();
  const std::int64_t evaluated0 = stats_.evaluated;
  const double eval_wall0 = stats_.eval_wall_s;
  double waiting = 0;
  std::vector<Record> out(tasks.size());
  std::vector<int> attempts(tasks.size(), 0);
  std::deque<std::size_t> queue;
  // Duplicates inside one batch are evaluated once.
  std::map<std::string, std::size_t> first_of;
  std::vector<std::pair<std::size_t, std::size_t>> dup;  // (i, first index)
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    const Record* hit = history_.find(tasks[i].key);
    if (hit && (hit->eval.ok || !opt_.retry_cached_failures)) {
      out[i] = *hit;
      ++stats_.cache_hits;
      if (on_done) on_done(i, out[i], true);
      continue;
    }
    auto [it, fresh] = first_of.emplace(tasks[i].key, i);
    if (!fresh) {
      dup.emplace_back(i, it->second);
      continue;
    }
    queue.push_back(i);
  }

  auto finish = [&](std::size_t i, Evaluation e, int rank) {
    ++attempts[i];
    if (!e.ok && attempts[i] <= opt_.retries) {
      queue.push_back(i);  // re-queue, maybe to another rank
      return;
    }
    Record r;
    r.task = tasks[i];
    r.eval = std::move(e);
    r.rank = rank;
    r.attempts = attempts[i];
    history_.append(r);
    out[i] = history_.records().back();
    ++stats_.evaluated;
    stats_.eval_wall_s += r.eval.wall_s;
    if (!r.eval.ok) ++stats_.failures;
    if (on_done) on_done(i, out[i], false);
  };

  const bool mpi = ranks_ > 1;
  std::vector<long> busy(static_cast<std::size_t>(std::max(ranks_, 1)), -1);  // rank -> task index
  std::future<Evaluation> local;
  long local_task = -1;
  std::size_t outstanding = 0;

  if (!mpi) {
    // In-process: evaluate right here, no thread.
    while (!queue.empty()) {
      const std::size_t i = queue.front();
      queue.pop_front();
      const auto tw = Clock::now();
      Evaluation e = evaluate_task(ev_, tasks[i]);
      waiting += seconds_since(tw);
      finish(i, std::move(e), 0);
    }
  }

  // Hands queued tasks to every idle slot (worker ranks, then rank 0's own
  // helper thread).  Called before results are recorded, so the fsync of
  // the history never delays a worker's next task.
  auto dispatch = [&] {
    for (int r = 1; r < ranks_ && !queue.empty(); ++r)
      if (busy[static_cast<std::size_t>(r)] < 0) {
        const std::size_t i = queue.front();
        queue.pop_front();
        nlohmann::json msg{{"id", i}, {"task", task_to_json(tasks[i])}};
        send_string(msg.dump(), r, kTagTask);
        busy[static_cast<std::size_t>(r)] = static_cast<long>(i);
        ++outstanding;
      }
    if (local_task < 0 && !queue.empty() && opt_.local_slot) {
      const std::size_t i = queue.front();
      queue.pop_front();
      local_task = static_cast<long>(i);
      ++outstanding;
      const Task* tp = &tasks[i];
      local = std::async(std::launch::async, [this, tp] { return evaluate_task(ev_, *tp); });
    }
  };

  struct Done {
    std::size_t i;
    Evaluation e;
    int rank;
  };
  while (mpi && (!queue.empty() || outstanding > 0)) {
    dispatch();
    // Wait for at least one completion, collect every ready one.
    std::vector<Done> done;
    const auto tw = Clock::now();
    while (done.empty() && outstanding > 0) {
      if (local_task >= 0 && local.wait_for(std::chrono::seconds(0)) == std::future_status::ready) {
        done.push_back({static_cast<std::size_t>(local_task), local.get(), 0});
        local_task = -1;
        --outstanding;
      }
      // Polled, never a blocking MPI_Probe: Open MPI's blocking wait spins
      // a core at 100 %, which a single long task (a baseline) or the last
      // tasks of a generation would take from the ranks' own threads.
      for (;;) {
        int flag = 0;
        MPI_Status st;
        if (outstanding > 0) MPI_Iprobe(MPI_ANY_SOURCE, kTagResult, MPI_COMM_WORLD, &flag, &st);
        if (!flag) break;
        const std::string msg = recv_string(st.MPI_SOURCE, kTagResult, nullptr);
        const nlohmann::json j = nlohmann::json::parse(msg);
        done.push_back({j.at("id").get<std::size_t>(), evaluation_from_json(j.at("eval")), st.MPI_SOURCE});
        busy[static_cast<std::size_t>(st.MPI_SOURCE)] = -1;
        --outstanding;
      }
      // (a millisecond when only workers are busy: their results wait that
      // long at most, against evaluations of seconds to minutes)
      if (done.empty()) std::this_thread::sleep_for(std::chrono::microseconds(local_task >= 0 ? 100 : 1000));
    }
    waiting += seconds_since(tw);
    dispatch();  // refill freed slots first ...
    for (auto& d : done) finish(d.i, std::move(d.e), d.rank);  // ... then record (fsync)
  }
  for (auto [i, first] : dup) {
    out[i] = out[first];
    ++stats_.cache_hits;
    if (on_done) on_done(i, out[i], true);
  }
  const double wall = seconds_since(t_run);
  if (stats_.evaluated > evaluated0)
    stats_.batches.push_back({static_cast<std::int64_t>(tasks.size()), stats_.evaluated - evaluated0, wall,
                              stats_.eval_wall_s - eval_wall0});
  stats_.run_wall_s += wall;
  stats_.coordinator_s += std::max(0.0, wall - waiting);
  return out;
}

}  // namespace bionicwear::opt
