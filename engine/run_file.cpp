#include "engine/run_file.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "core/physics.hpp"
#include "core/version.hpp"
#include "engine/output_path.hpp"
#include "engine/run_file_impl.hpp"
#include "engine/simulation.hpp"
#include "engine/statistics.hpp"
#include "runfile/writing.hpp"

namespace bedload {

namespace rs = run_schema;
using namespace run_writing;  // the HDF5 pieces: groups, attributes, series
using run_file_parts::optional_to_nan;
using run_file_parts::put_profile;
static_assert(std::uint8_t(EventKind::bed_impact) == rs::events::kBedImpact &&
              std::uint8_t(EventKind::particle_collision) == rs::events::kParticleCollision &&
              std::uint8_t(EventKind::stop) == rs::events::kStop &&
              std::uint8_t(EventKind::relaunch) == rs::events::kRelaunch);

namespace {
// Rows per trajectory chunk. A flush at a block end leaves the last chunk partly
// filled; the next flush rewrites it, compressed, at a new place (freed space is not
// reused), so those rows are stored twice. With a chunk that divides a block's frames,
// every block ends at the same place in a chunk: pick the divisor that leaves the
// fewest rows behind (usually one, the frame at t = 0), and the larger on a tie.
hsize_t trajectory_chunk_rows(const Scene& sc, hsize_t width) {
    // At least one row: above 64 Ki particles a chunk is one frame (Series splits it).
    const hsize_t cap =
        std::max<hsize_t>(1, std::min<hsize_t>(4096, 65536 / std::max<hsize_t>(width, 1)));
    const auto steps = [&](double t) { return hsize_t(std::llround(t / sc.numerics.dt)); };
    const hsize_t stride = hsize_t(sc.run.output_stride),
                  block = std::max<hsize_t>(1, steps(sc.run.block));
    if (block % stride != 0) return std::min<hsize_t>(cap, 256);
    const hsize_t frames = block / stride, first = steps(sc.run.spin_up) / stride + 1;
    hsize_t best = std::min(cap, frames), left = first % best;
    for (hsize_t c = std::min<hsize_t>(64, frames); c <= std::min(cap, frames); ++c)
        if (frames % c == 0 && first % c <= left) best = c, left = first % c;
    return best;
}

constexpr hsize_t kEventChunkRows = 4096;  // Series' cap (docs/performance.md)

}  // namespace

RunFileWriter::RunFileWriter(const std::string& final_path, Open open,
                             const RunFileEncoding& encoding)
    : lock_(claim_output(final_path)),
      impl_(std::make_unique<Impl>()),
      final_path_(final_path),
      part_path_(final_path + ".part") {
    impl_->part_path = part_path_;
    impl_->encoding = encoding;
    if (open == Open::resume) {
        record_hdf5_errors();
        try {
            impl_->file = H5::H5File(part_path_, H5F_ACC_RDWR);
        } catch (const H5::Exception&) {
            throw PartUnreadable(fmt::format("{}: cannot open it as HDF5", part_path_));
        }
        published_ = true;  // the interrupted run's .part, under its own name
        finished_ = true;   // untouched until reopen() succeeds
        return;
    }
    // Written under a temporary name and renamed by begin() once its header (the root
    // attributes, the scene, the layout) is on disk, so that a .part never exists
    // half-created: the flush that writes the header is the one that a kill would most
    // likely interrupt. A leftover of a run killed while creating is ours to replace (we
    // hold the lock), and removed first so that a link there is never followed.
    const std::string creating = OutputNames(final_path).creating;
    std::error_code ec;
    std::filesystem::remove(creating, ec);
    record_hdf5_errors();
    try {
        H5::FileCreatPropList fcpl;
        H5Pset_obj_track_times(fcpl.getId(), false);
        // Freed file space is never reused: a compressed chunk rewritten at a block moves,
        // and reusing its old place would overwrite what the last flush points to, so a
        // run killed during a flush would leave a .part with unreadable chunks.
        H5Pset_file_space_strategy(fcpl.getId(), H5F_FSPACE_STRATEGY_NONE, false, 1);
        impl_->file = H5::H5File(creating, H5F_ACC_EXCL, fcpl);
        set_attr(impl_->file, rs::root::schema, std::string(rs::kSchema));
        set_attr(impl_->file, rs::root::code_version, std::string(bedload::code_version()));
        set_attr_flag(impl_->file, rs::root::complete, false);
        set_attr(impl_->file, rs::root::status, std::string("running"));
        // Every root attribute a later flush sets exists from the start: a flush then
        // overwrites values in place and never grows the root's header, so a kill in
        // the middle of one leaves the root (and the status) readable.
        set_attr_int(impl_->file, rs::root::steps_written, 0);
        set_attr_flag(impl_->file, rs::root::converged, false);
        impl_->file.flush(H5F_SCOPE_GLOBAL);
    } catch (const H5::Exception& e) {
        std::filesystem::remove(creating, ec);
        static_cast<void>(impl_.release());  // not closed, as abandon() says
        run_writing::note_unclosed_file();
        throw InputError(
            fmt::format("{}: cannot create the run file: {}", creating, hdf5_failure(e)));
    }
}

void RunFileWriter::publish_part() {
    const std::string creating = creating_path();
    sync_file(creating);
    std::error_code ec;
    std::filesystem::rename(creating, part_path_, ec);
    if (ec)
        throw RunFileError(
            fmt::format("cannot rename {} to {}: {}", creating, part_path_, ec.message()));
    published_ = true;
}

RunFileWriter::~RunFileWriter() {
    if (hdf5_failed_) {
        abandon();
        return;
    }
    try {
        if (!finished_) {  // the run stopped before finish(): say why in the .part
            const bool interrupted = interrupt_ && interrupt_->load();
            set_attr(impl_->file, rs::root::status,
                     std::string(interrupted ? "interrupted" : "failed"));
            if (!interrupted && !failure_.empty())
                set_attr(impl_->file, rs::root::failure, failure_);
            impl_->file.flush(H5F_SCOPE_GLOBAL);
        }
        impl_->file.close();
        // Stopped before begin() (in the pre-run): the .part says why, header and all.
        if (!published_ && !discarded_) publish_part();
    } catch (...) {
    }
    std::error_code ec;
    if (discarded_) std::filesystem::remove(published_ ? part_path_ : creating_path(), ec);
}

std::string RunFileWriter::creating_path() const {
    return OutputNames(final_path_).creating;
}

void RunFileWriter::write_failed(const std::string& reason) {
    hdf5_failed_ = true;
    if (failure_.empty()) failure_ = reason;
}

void RunFileWriter::abandon() noexcept {
    try {  // as far as HDF5 still can: the .part says `failed` and why
        set_attr(impl_->file, rs::root::status, std::string("failed"));
        set_attr(impl_->file, rs::root::failure, failure_);
        impl_->file.flush(H5F_SCOPE_GLOBAL);
    } catch (...) {
    }
    // Not closed: libhdf5 1.10 fails to close a file it failed to write and then crashes
    // at its own shutdown. The .part stays as the last flush left it; a file still under
    // its temporary name holds nothing simulated and goes.
    static_cast<void>(impl_.release());
    std::error_code ec;
    if (!published_) std::filesystem::remove(creating_path(), ec);
    run_writing::note_unclosed_file();
}

void RunFileWriter::Impl::write_scene(const Scene& sc) {
    set_attr(file, rs::root::mode, to_string(sc.mode));
    set_attr(file, rs::root::scene_name, sc.name);
    H5::StrType st = string_type();
    H5::DataSet ds =
        file.createDataSet(rs::kScene.name(), st, H5::DataSpace(H5S_SCALAR), dataset_plist());
    const std::string yaml = emit_scene(sc);
    const char* c = yaml.c_str();
    ds.write(&c, st);
    set_attr(ds, rs::kSceneFormat,
             std::string("YAML: the effective scene (bedload run RUN.h5 re-runs it)"));
}

void RunFileWriter::Impl::write_run(const Scene& sc, std::optional<double> domain_length,
                                    const Derived& derived) {
    H5::Group run = make_group(file, rs::kRun);
    set_attr_int(run, rs::run::N, std::int64_t(n));
    set_attr(run, rs::run::L, domain_length ? *domain_length : std::nan(""));
    set_attr(run, rs::run::dt, sc.numerics.dt);
    set_attr_int(run, rs::run::seed, std::int64_t(sc.run.seed));
    std::string effects;
    for (const auto& e : sc.effects.names()) effects += (effects.empty() ? "" : ",") + e;
    set_attr(run, rs::run::effects, effects);
    set_attr(run, rs::run::integrator, to_string(sc.numerics.integrator));
    set_attr(run, rs::run::collision_timing, to_string(sc.numerics.collision_timing));
    set_attr(run, rs::run::tau_star, derived.tau_star);
    set_attr(run, rs::run::mpm_rate, derived.mpm_rate);
    set_attr(run, rs::run::settling_speed, derived.settling_speed);
    set_attr(run, rs::run::relaxation_time, derived.relaxation_time);
    set_attr(run, rs::run::stop_speed, derived.stop_speed);
    set_attr(run, rs::run::u_star, sc.flow.u_star);
    set_attr(run, rs::run::diameter, sc.sediment.diameter);
}

void RunFileWriter::Impl::create_trajectories(const Scene& sc,
                                              std::optional<double> domain_length) {
    namespace tr = rs::trajectories;
    subset = sc.output.particles;
    if (subset.empty())
        for (std::size_t i = 0; i < n; ++i) subset.push_back(int(i));
    traj = make_group(file, rs::kTrajectories);
    const hsize_t w = subset.size();
    const auto& ft = float32 ? H5::PredType::NATIVE_FLOAT : H5::PredType::NATIVE_DOUBLE;
    const hsize_t rows = trajectory_chunk_rows(sc, w);
    const auto enc = encoding.trajectories;
    t = Series(traj, tr::t, H5::PredType::NATIVE_DOUBLE, 0, rows, enc);
    x = Series(traj, tr::x, ft, w, rows, enc);
    y = Series(traj, tr::y, ft, w, rows, enc);
    u = Series(traj, tr::u, ft, w, rows, enc);
    v = Series(traj, tr::v, ft, w, rows, enc);
    resting = Series(traj, tr::resting, H5::PredType::NATIVE_UINT8, w, rows, enc);
    wraps = Series(traj, tr::wraps, H5::PredType::NATIVE_INT32, w, rows, enc);
    set_attr(x.dataset(), tr::x_length, domain_length ? *domain_length : std::nan(""));
    set_attr(x.dataset(), tr::x_wrapped,
             std::string(domain_length ? "x in [0, L)" : "not wrapped"));
    H5::DataSet ids = traj.createDataSet(tr::particles.name(), H5::PredType::NATIVE_INT32,
                                         H5::DataSpace(1, &w), dataset_plist());
    ids.write(subset.data(), H5::PredType::NATIVE_INT);
    set_attr_int(traj, tr::stride_steps, sc.run.output_stride);
}

void RunFileWriter::Impl::create_events() {
    namespace ev = rs::events;
    events = make_group(file, rs::kEvents);
    set_attr(events, ev::kinds, std::string(kEventKindNames));
    // kEventChunkRows rows a chunk: a flush rewrites at most one partly filled chunk of
    // each series, and fewer, larger chunks keep the chunk index small at 10^7 events.
    const auto enc = encoding.events;
    const hsize_t rows = kEventChunkRows;
    ev_t = Series(events, ev::t, H5::PredType::NATIVE_DOUBLE, 0, rows, enc);
    ev_kind = Series(events, ev::kind, H5::PredType::NATIVE_UINT8, 0, rows, enc);
    ev_i = Series(events, ev::i, H5::PredType::NATIVE_INT32, 0, rows, enc);
    ev_j = Series(events, ev::j, H5::PredType::NATIVE_INT32, 0, rows, enc);
    ev_x = Series(events, ev::x, H5::PredType::NATIVE_DOUBLE, 0, rows, enc);
    ev_y = Series(events, ev::y, H5::PredType::NATIVE_DOUBLE, 0, rows, enc);
}

void RunFileWriter::Impl::create_stats(hsize_t bins) {
    namespace sb = rs::stats_blocks;
    namespace sh = rs::stats_hops;
    const auto& f64 = H5::PredType::NATIVE_DOUBLE;
    stats = make_group(file, rs::kStats);
    blocks = make_group(stats, rs::kStatsBlocks);
    hops = make_group(stats, rs::kStatsHops);
    // One row per block and one row per chunk: a chunk is written once, never rewritten.
    blk_pdf = Series(blocks, sb::existence_pdf, f64, bins, 1);
    blk_u = Series(blocks, sb::u_over_ustar, f64, bins, 1);
    blk_mean_u = Series(blocks, sb::mean_u, f64, 0, 1);
    blk_transport = Series(blocks, sb::transport_rate, f64, 0, 1);
    blk_collisions = Series(blocks, sb::collisions_per_second, f64, 0, 1);
    hop_h = Series(hops, sh::height_over_d, f64, 0);
    hop_l = Series(hops, sh::length_over_d, f64, 0);
    hop_d = Series(hops, sh::duration, f64, 0);
    seq_hops = Series(hops, sh::hops_per_sequence, f64, 0);
}

void RunFileWriter::Impl::write_prerun(const Prerun& prerun, const std::vector<double>& y_over_d) {
    H5::Group pg = make_group(file, rs::kPrerun);
    put_profile(pg, rs::prerun::profile, y_over_d, prerun.summary.existence_pdf, prerun.pdf_stderr,
                optional_to_nan(prerun.summary.u_over_ustar), prerun.u_over_ustar_stderr);
    set_attr(pg, rs::prerun::mean_u, prerun.mean_u);
    set_attr(pg, rs::prerun::simulated, prerun.simulated);
    set_attr_flag(pg, rs::prerun::converged, prerun.converged);
}

void RunFileWriter::begin(const Scene& sc, std::size_t n, std::optional<double> length,
                          const Prerun* prerun, const Derived& derived) {
    Impl& m = *impl_;
    m.scene = sc;
    m.n = n;
    m.float32 = sc.output.float32;
    m.write_scene(sc);
    m.write_run(sc, length, derived);
    if (m.pickup) {
        m.create_ragged_trajectories(sc, length);
        m.create_pickup();
    } else {
        m.create_trajectories(sc, length);
    }
    m.create_events();
    Statistics probe(sc, 1, 1.0);
    m.create_stats(probe.bins());
    if (prerun) m.write_prerun(*prerun, probe.bin_centres_d());
    // Likewise every statistic, count, check and timing, with the values of a run not
    // yet begun: the flushes that follow overwrite them in place.
    m.write_stats(stats_record(probe, 0, 0, 0));
    RunOutcome none;
    none.effective = sc;
    m.write_counts(none);
    m.write_checks(none);
    m.write_timing(none);
    m.file.flush(H5F_SCOPE_GLOBAL);
    publish_part();
}

void RunFileWriter::set_pickup_run() {
    impl_->pickup = true;
}

void RunFileWriter::Impl::write_counts(const RunOutcome& o) {
    namespace c = rs::counts;
    H5::Group g = open_or_make_group(file, rs::kCounts);
    set_attr_int(g, c::bed_impacts, std::int64_t(o.counters.bed_impacts));
    set_attr_int(g, c::particle_collisions, std::int64_t(o.counters.particle_collisions));
    set_attr_int(g, c::stops, std::int64_t(o.counters.stops));
    set_attr_int(g, c::elastic_fallbacks, std::int64_t(o.counters.elastic_fallbacks));
    set_attr_int(g, c::relaunches, std::int64_t(o.counters.relaunches));
    set_attr_int(g, c::relaunch_waits, std::int64_t(o.counters.relaunch_waits));
    set_attr_int(g, c::pinned, std::int64_t(o.counters.pinned));
}

void RunFileWriter::Impl::write_checks(const RunOutcome& o) {
    namespace c = rs::checks;
    const double d = o.effective.sediment.diameter;
    H5::Group g = open_or_make_group(file, rs::kChecks);
    set_attr_int(g, c::nan_count, std::int64_t(o.nan_count));
    set_attr(g, c::max_overlap, o.counters.max_overlap / d);
    set_attr(g, c::max_momentum_error, o.counters.max_momentum_error);
    set_attr_int(g, c::energy_gains, std::int64_t(o.counters.energy_gains));
    set_attr(g, c::max_relative_energy_gain, o.counters.max_relative_energy_gain);
    set_attr_int(g, c::max_events_in_step, std::int64_t(o.counters.max_events_in_step));
}

void RunFileWriter::Impl::write_timing(const RunOutcome& o) {
    namespace t = rs::timing;
    H5::Group g = open_or_make_group(file, rs::kTiming);
    set_attr(g, t::wall, o.times.wall);
    set_attr(g, t::prerun, o.times.prerun);
    set_attr(g, t::forces_integration, o.times.forces_integration);
    set_attr(g, t::bed_contacts, o.times.bed_contacts);
    set_attr(g, t::pair_contacts, o.times.pair_contacts);
    set_attr(g, t::statistics, o.times.statistics);
    set_attr(g, t::output, o.times.output);
    set_attr(g, t::output_wait, o.times.output_wait);
    set_attr(g, t::writer, o.times.writer);
    set_attr(g, t::checkpoint, o.times.checkpoint);
    set_attr_int(g, t::flushes, std::int64_t(flushes));
}

void RunFileWriter::finish(const RunOutcome& o, const StatsRecord& stats) {
    if (hdf5_failed_) return;  // the destructor marks the .part, as far as HDF5 still can
    // Stopped before begin() or reopen() (placing the particles, say): there is nothing to
    // finish, and the destructor says why in the file.
    if (!published_ || finished_) return;
    Impl& m = *impl_;
    try {
        m.write_stats(stats);
        H5::Group run = m.file.openGroup(rs::kRun.name());
        set_attr(run, rs::run::t_end, o.simulated);
        set_attr_int(run, rs::run::steps, std::int64_t(o.steps));
        // Everything is written now: the steps of the run, whenever the last flush was.
        set_attr_int(m.file, rs::root::steps_written, std::int64_t(o.steps));
        set_attr_flag(m.file, rs::root::converged, o.converged);
        m.write_counts(o);
        m.write_checks(o);
        if (o.fluid) write_fluid(m.file, *o.fluid, m.scene);
        m.write_timing(o);

        const bool interrupted = !o.complete && interrupt_ && interrupt_->load();
        const std::string status = o.complete                        ? "complete"
                                   : interrupted || failure_.empty() ? "interrupted"
                                                                     : "failed";
        set_attr(m.file, rs::root::status, status);
        if (status == "failed") set_attr(m.file, rs::root::failure, failure_);
        set_attr_flag(m.file, rs::root::complete, o.complete);
        m.file.flush(H5F_SCOPE_GLOBAL);
        m.file.close();
    } catch (const H5::Exception& e) {
        const std::string why = hdf5_failure(e);
        write_failed(why);
        throw RunFileError(fmt::format("cannot write the run file: {}", why));
    }
    finished_ = true;
    if (o.complete) {
        sync_file(part_path_);  // on disk before its name says it is complete
        std::filesystem::rename(part_path_, final_path_);
    }
}

}  // namespace bedload