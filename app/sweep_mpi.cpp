// The MPI runner, built as the module libbedload_sweep_mpi.so (app/sweep_mpi_plugin.hpp).
#include <fmt/format.h>

#include "app/sweep_mpi_plugin.hpp"
// The C interface only: the C++ bindings would need libmpi_cxx.
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <stdexcept>
#include <thread>

namespace bedload::app {

namespace {

constexpr int kRequest = 1;  // worker -> 0: [free slots, then (task, status, wall)...]
constexpr int kAssign = 2;   // 0 -> worker: tasks to run; [-1] when none are left
constexpr int kDone = 3;     // worker -> 0: [-1, then (task, status, wall)...]

void nap() {
    std::this_thread::sleep_for(std::chrono::microseconds(500));
}

// Rank 0's naps between its polls (of its own runs, and of the other ranks) while nothing
// happens: from 500 us, twice as long after each idle poll, up to 20 ms, and short again
// once something happened. A rank waiting for work waits at most that long (runs of a
// sweep take seconds), and rank 0's own run is not woken 2000 times a second by its
// coordinator: on these machines each wake-up costs the run it shares a core with.
class Backoff {
  public:
    void idle() {
        std::this_thread::sleep_for(nap_);
        nap_ = std::min(2 * nap_, std::chrono::microseconds(20000));
    }
    void busy() { nap_ = std::chrono::microseconds(500); }

  private:
    std::chrono::microseconds nap_{500};
};

// Completes `req` without spinning: MPI_Test with short sleeps.
void idle_wait(MPI_Request& req) {
    int done = 0;
    while (MPI_Test(&req, &done, MPI_STATUS_IGNORE), !done) nap();
}

void append(std::vector<double>& msg, std::size_t task, const ChildResult& r) {
    msg.insert(msg.end(), {double(task), double(r.status), r.wall_s});
}

void record(const std::vector<double>& msg, int rank, std::vector<ChildResult>& results) {
    for (std::size_t k = 1; k + 2 < msg.size(); k += 3) {
        ChildResult& r = results[std::size_t(msg[k])];
        r.ran = true;
        r.status = int(msg[k + 1]);
        r.wall_s = msg[k + 2];
        r.rank = rank;
    }
}

std::vector<double> receive(int source, int tag, MPI_Status& st) {
    int count = 0;
    MPI_Get_count(&st, MPI_DOUBLE, &count);
    std::vector<double> msg(static_cast<std::size_t>(count));
    MPI_Recv(msg.data(), count, MPI_DOUBLE, source, tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    return msg;
}

std::vector<ChildResult> coordinate(const MpiWorld& world, ChildSlots& slots,
                                    const std::vector<ChildRun>& runs,
                                    const std::vector<std::size_t>& pending) {
    std::vector<ChildResult> results(runs.size());
    std::size_t next = 0;
    int workers_left = world.size - 1;
    Backoff backoff;
    while (workers_left > 0 || next < pending.size() || !slots.idle()) {
        bool busy = false;
        for (; next < pending.size() && slots.free(); ++next)
            slots.start(pending[next], runs[pending[next]]);
        ChildResult r;
        for (long task; (task = slots.reap(false, r)) >= 0; busy = true) results[task] = r;
        int flag = 0;
        MPI_Status st;
        while (MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st), flag) {
            busy = true;
            const std::vector<double> msg = receive(st.MPI_SOURCE, st.MPI_TAG, st);
            record(msg, st.MPI_SOURCE, results);
            if (st.MPI_TAG == kDone) {
                --workers_left;
                continue;
            }
            std::vector<long> give;
            for (int k = 0; k < int(msg.at(0)) && next < pending.size(); ++k)
                give.push_back(long(pending[next++]));
            if (give.empty()) give.push_back(-1);
            MPI_Send(give.data(), int(give.size()), MPI_LONG, st.MPI_SOURCE, kAssign,
                     MPI_COMM_WORLD);
        }
        if (busy)
            backoff.busy();
        else
            backoff.idle();
    }
    return results;
}

void work(ChildSlots& slots, const std::vector<ChildRun>& runs, int jobs) {
    std::vector<double> done;  // results not yet reported
    bool more = true;
    while (more || !slots.idle()) {
        if (more && slots.free()) {
            ChildResult r;
            for (long task; (task = slots.reap(false, r)) >= 0;) append(done, std::size_t(task), r);
            std::vector<double> msg = {double(jobs - slots.running())};
            msg.insert(msg.end(), done.begin(), done.end());
            done.clear();
            MPI_Request req;
            MPI_Isend(msg.data(), int(msg.size()), MPI_DOUBLE, 0, kRequest, MPI_COMM_WORLD, &req);
            idle_wait(req);
            MPI_Status st;
            int flag = 0;
            while (MPI_Iprobe(0, kAssign, MPI_COMM_WORLD, &flag, &st), !flag) nap();
            int count = 0;
            MPI_Get_count(&st, MPI_LONG, &count);
            std::vector<long> give(static_cast<std::size_t>(count));
            MPI_Recv(give.data(), count, MPI_LONG, 0, kAssign, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
            for (long t : give) {
                if (t < 0)
                    more = false;
                else
                    slots.start(std::size_t(t), runs[std::size_t(t)]);
            }
            continue;
        }
        ChildResult r;
        const long task = slots.reap(true, r);
        if (task >= 0) append(done, std::size_t(task), r);
    }
    std::vector<double> msg = {-1.0};
    msg.insert(msg.end(), done.begin(), done.end());
    MPI_Request req;
    MPI_Isend(msg.data(), int(msg.size()), MPI_DOUBLE, 0, kDone, MPI_COMM_WORLD, &req);
    idle_wait(req);
}

void start(MpiWorld& w) {
    int provided = 0;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SINGLE, &provided);
    MPI_Comm_rank(MPI_COMM_WORLD, &w.rank);
    MPI_Comm_size(MPI_COMM_WORLD, &w.size);
    MPI_Comm node;
    MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, w.rank, MPI_INFO_NULL, &node);
    MPI_Comm_size(node, &w.local_size);
    MPI_Comm_free(&node);
}

void idle_barrier() {
    MPI_Request req;
    MPI_Ibarrier(MPI_COMM_WORLD, &req);
    idle_wait(req);
}

void stop() {
    idle_barrier();
    MPI_Finalize();
}

bool share(bool ok, std::vector<std::size_t>& pending) {
    std::vector<long> msg = {ok ? long(pending.size()) : -1L};
    for (std::size_t t : pending) msg.push_back(long(t));
    long n = msg[0];
    MPI_Request req;
    MPI_Ibcast(&n, 1, MPI_LONG, 0, MPI_COMM_WORLD, &req);
    idle_wait(req);
    if (n < 0) return false;
    msg.resize(std::size_t(n) + 1);
    MPI_Ibcast(msg.data() + 1, int(n), MPI_LONG, 0, MPI_COMM_WORLD, &req);
    idle_wait(req);
    pending.assign(msg.begin() + 1, msg.end());
    return true;
}

void run(const MpiWorld& world, ChildSlots& slots, const std::vector<ChildRun>& runs,
         const std::vector<std::size_t>& pending, int jobs, std::vector<ChildResult>& results) {
    if (world.rank == 0)
        results = coordinate(world, slots, runs, pending);
    else
        work(slots, runs, jobs);
}

const MpiRunner kRunner = {kMpiRunnerAbi, start, stop, idle_barrier, share, run};

}  // namespace

}  // namespace bedload::app

extern "C" const bedload::app::MpiRunner* bedload_sweep_mpi_runner() {
    return &bedload::app::kRunner;
}
