#include "app/sweep_runner.hpp"

#include <sched.h>
#include <signal.h>
#include <sys/wait.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <stdexcept>
#include <thread>

#include "core/child_process.hpp"

namespace bedload::app {

namespace {
volatile std::sig_atomic_t g_stop = 0;
extern "C" void on_stop(int) {
    g_stop = 1;
}
}  // namespace

void stop_on_signals() {
    struct sigaction sa {};
    sa.sa_handler = on_stop;  // no SA_RESTART: a blocking wait returns to see the flag
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
}

double monotonic_seconds() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

int available_cores() {
    cpu_set_t set;
    CPU_ZERO(&set);
    if (sched_getaffinity(0, sizeof set, &set) == 0) return std::max(1, CPU_COUNT(&set));
    return std::max(1, int(std::thread::hardware_concurrency()));
}

ChildSlots::ChildSlots(std::string binary, int capacity, int threads)
    : binary_(std::move(binary)),
      capacity_(std::max(1, capacity)),
      threads_(std::max(1, threads)) {}

ChildSlots::~ChildSlots() {
    for (const auto& [pid, r] : running_) kill(pid, SIGTERM);
    for (const auto& [pid, r] : running_) wait_child(pid);
}

void ChildSlots::start(std::size_t task, const ChildRun& run) {
    const std::string threads = std::to_string(threads_);
    ChildCommand c;
    c.program = binary_;
    c.argv = {"bedload", "run", run.scene, "-o", run.output, "--threads", threads};
    c.err = run.log;
    // The child's OpenMP threads: exactly its share, whatever the environment says.
    c.env = {"OMP_NUM_THREADS=" + threads};
    // A run outlives no runner: one left going would hold its output's lock against the
    // sweep that resumes this one.
    c.end_with_parent = true;
    running_[start_child(c)] = {task, monotonic_seconds()};
}

long ChildSlots::reap(bool wait, ChildResult& result) {
    if (running_.empty()) return -1;
    int status = 0;
    pid_t pid = 0;
    do {
        if (g_stop)
            throw std::runtime_error(
                "interrupted; the runs in progress are stopped and keep their .part files, "
                "and the same command resumes the sweep");
        pid = waitpid(-1, &status, wait ? 0 : WNOHANG);
    } while (pid < 0 && errno == EINTR);
    if (pid <= 0) return -1;
    const auto it = running_.find(pid);
    if (it == running_.end()) return -1;
    result.ran = true;
    result.status = exit_code(status);
    result.wall_s = monotonic_seconds() - it->second.started;
    const long task = long(it->second.task);
    running_.erase(it);
    return task;
}

std::vector<ChildResult> run_local(const std::string& binary, const std::vector<ChildRun>& runs,
                                   const std::vector<std::size_t>& pending, int jobs, int threads,
                                   const std::function<void(std::size_t)>& on_done) {
    std::vector<ChildResult> results(runs.size());
    ChildSlots slots(binary, jobs, threads);
    std::size_t next = 0;
    long done = -1;  // the task last reaped, handed to on_done once its successor runs
    while (next < pending.size() || !slots.idle()) {
        while (next < pending.size() && slots.free()) {
            slots.start(pending[next], runs[pending[next]]);
            ++next;
        }
        if (done >= 0 && on_done) on_done(std::size_t(done));
        done = -1;
        ChildResult r;
        const long task = slots.reap(true, r);
        if (task < 0) continue;
        results[std::size_t(task)] = r;
        done = task;
    }
    if (done >= 0 && on_done) on_done(std::size_t(done));
    return results;
}

}  // namespace bedload::app
