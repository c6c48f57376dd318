// The HDF5 run file (spec 4; layout in docs/run-file.md). Written as RUN.h5.part,
// flushed after every block, renamed to RUN.h5 only when the run completes.
#pragma once
#include <H5Cpp.h>

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/events.hpp"
#include "core/scene.hpp"
#include "engine/state.hpp"

namespace bedload {

struct Interrupted : std::runtime_error {
    using std::runtime_error::runtime_error;
};

struct Derived;
struct Prerun;
struct RunOutcome;
class Statistics;

inline constexpr const char* kRunSchema = "bedload-run/1";

class RunFileWriter {
  public:
    // Creates `final_path` + ".part" at once, so an unwritable path fails before the run.
    explicit RunFileWriter(const std::string& final_path);
    ~RunFileWriter();
    RunFileWriter(const RunFileWriter&) = delete;
    RunFileWriter& operator=(const RunFileWriter&) = delete;

    void begin(const Scene& effective, std::size_t n, std::optional<double> length,
               const Prerun* prerun, const Derived& derived);
    void frame(double t, const ParticleArrays& s);             // buffered
    void events(const std::vector<Event>& step_events);        // buffered, filtered
    void block(const Statistics& stats, std::uint64_t steps);  // writes buffers and flushes
    // Writes the buffered frames and events now, whatever block()'s once-a-second rule
    // would do (the output benchmark's measure of a frame's whole cost).
    void flush();
    void set_failure(const std::string& message) { failure_ = message; }
    // The flag the signal handler sets. A run that stops while it is set is marked
    // `interrupted` (not `failed`), also when it stops before finish() (in the pre-run).
    void watch_interrupt(const std::atomic<bool>* flag) { interrupt_ = flag; }
    // Final statistics, counts, checks and timings; renames to the final path if complete.
    void finish(const RunOutcome& outcome, const Statistics& stats);

    const std::string& part_path() const { return part_path_; }

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
    std::string final_path_, part_path_;
    std::string failure_;
    const std::atomic<bool>* interrupt_ = nullptr;
    bool finished_ = false;
};

struct Trajectories {
    std::vector<double> t;           // [F]
    std::vector<int> particles;      // [M] ids
    std::vector<double> x, y, u, v;  // [F * M], row-major by frame
    std::size_t frames() const { return t.size(); }
    std::size_t count() const { return particles.size(); }
};

struct EventLog {
    std::vector<double> t, x, y;
    std::vector<std::uint8_t> kind;
    std::vector<std::int32_t> i, j;
    std::size_t size() const { return t.size(); }
};

// Reads run files, complete or not; throws InputError with a one-line reason.
class RunFileReader {
  public:
    explicit RunFileReader(const std::string& path);

    const std::string& path() const { return path_; }
    H5::H5File& file() { return file_; }
    std::string scene_yaml();
    bool complete();
    std::string status();

    bool has(const std::string& object_path);
    std::vector<double> doubles(const std::string& dataset_path);
    std::vector<std::int64_t> integers(const std::string& dataset_path);
    std::vector<std::size_t> shape(const std::string& dataset_path);
    double attr_double(const std::string& object_path, const std::string& name);
    std::int64_t attr_int(const std::string& object_path, const std::string& name);
    std::string attr_string(const std::string& object_path, const std::string& name);
    bool has_attr(const std::string& object_path, const std::string& name);
    std::vector<std::string> attr_names(const std::string& object_path);

    // Frames with t in [t0, t1].
    Trajectories trajectories(double t0 = -1e300, double t1 = 1e300);
    EventLog events();

  private:
    std::string path_;
    H5::H5File file_;
};

}  // namespace bedload
