// The sweep's runner: each run is a child `bedload run SCENE -o RUN.h5 --threads T`
// (posix_spawn, so that it is safe beside MPI), `jobs` at a time on this machine. The
// distributed runner (app/sweep_mpi.*) hands the same runs out to ranks as they free up.
#pragma once
#include <sys/types.h>

#include <functional>
#include <map>
#include <string>
#include <vector>

namespace bedload::app {

struct ChildRun {
    std::string scene, output, log;  // scene file, run file, standard error
};

struct ChildResult {
    bool ran = false;
    int status = 0;     // exit status; 128 + signal when killed
    double wall_s = 0;  // the child's wall time
    int rank = 0;       // the MPI rank that ran it
};

// Up to `capacity` children at once. start and reap are virtual so that the MPI runner, a
// module loaded only under a launcher (app/sweep_mpi_loader.cpp), calls them through the
// object it is handed rather than by symbol.
class ChildSlots {
  public:
    ChildSlots(std::string binary, int capacity, int threads);
    virtual ~ChildSlots();  // ends (SIGTERM) and reaps children still running
    ChildSlots(const ChildSlots&) = delete;
    ChildSlots& operator=(const ChildSlots&) = delete;

    bool free() const { return int(running_.size()) < capacity_; }
    bool idle() const { return running_.empty(); }
    int running() const { return int(running_.size()); }
    // Starts run `task`; throws when the binary cannot be started.
    virtual void start(std::size_t task, const ChildRun& run);
    // Reaps one finished child (blocking, or not when `wait` is false): its task, or -1.
    virtual long reap(bool wait, ChildResult& result);

  private:
    struct Running {
        std::size_t task;
        double started;
    };
    std::string binary_;
    int capacity_, threads_;
    std::map<pid_t, Running> running_;
};

// Runs the tasks `pending` of `runs`, `jobs` at a time with `threads` threads each, in the
// order given; `on_done` (when set) is called with each task as it ends, after the next
// ones have started.
std::vector<ChildResult> run_local(const std::string& binary, const std::vector<ChildRun>& runs,
                                   const std::vector<std::size_t>& pending, int jobs, int threads,
                                   const std::function<void(std::size_t)>& on_done = {});

// SIGINT and SIGTERM stop the sweep: the children get SIGTERM (each keeps its .part).
void stop_on_signals();

// The cores this process may run on (its CPU affinity).
int available_cores();
// Seconds on a monotonic clock.
double monotonic_seconds();

}  // namespace bedload::app
