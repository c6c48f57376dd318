#include "engine/run_file.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "core/physics.hpp"
#include "engine/simulation.hpp"
#include "engine/statistics.hpp"

namespace bedload {

namespace {

// Object timestamps off, so that the same scene and seed give identical datasets.
H5::DSetCreatPropList dataset_plist() {
    H5::DSetCreatPropList p;
    H5Pset_obj_track_times(p.getId(), false);
    return p;
}
H5::Group make_group(H5::H5Location& parent, const std::string& name) {
    hid_t gcpl = H5Pcreate(H5P_GROUP_CREATE);
    H5Pset_obj_track_times(gcpl, false);
    hid_t id = H5Gcreate2(parent.getId(), name.c_str(), H5P_DEFAULT, gcpl, H5P_DEFAULT);
    H5Pclose(gcpl);
    if (id < 0) throw std::runtime_error("cannot create HDF5 group " + name);
    H5::Group g(id);  // takes its own reference to the id
    H5Gclose(id);
    return g;
}

H5::StrType string_type() {
    H5::StrType t(H5::PredType::C_S1, H5T_VARIABLE);
    t.setCset(H5T_CSET_UTF8);
    return t;
}

// A scalar attribute is created once and afterwards overwritten in place: removing and
// re-creating it at every block would reallocate object-header space each time.
H5::Attribute scalar_attr(H5::H5Object& obj, const std::string& name, const H5::DataType& type) {
    if (obj.attrExists(name)) return obj.openAttribute(name);
    return obj.createAttribute(name, type, H5::DataSpace(H5S_SCALAR));
}
void set_attr(H5::H5Object& obj, const std::string& name, const std::string& value) {
    const H5::StrType t = string_type();
    const char* c = value.c_str();
    scalar_attr(obj, name, t).write(t, &c);
}
void set_attr(H5::H5Object& obj, const std::string& name, double value) {
    scalar_attr(obj, name, H5::PredType::NATIVE_DOUBLE).write(H5::PredType::NATIVE_DOUBLE, &value);
}
void set_attr_int(H5::H5Object& obj, const std::string& name, std::int64_t value) {
    scalar_attr(obj, name, H5::PredType::NATIVE_INT64).write(H5::PredType::NATIVE_INT64, &value);
}
void set_attr_flag(H5::H5Object& obj, const std::string& name, bool value) {
    const std::uint8_t v = value ? 1 : 0;
    scalar_attr(obj, name, H5::PredType::NATIVE_UINT8).write(H5::PredType::NATIVE_UINT8, &v);
}

// A fixed-size 1-D double dataset, created once and overwritten at each block.
void put(H5::Group& g, const std::string& name, const std::vector<double>& data,
         const std::string& units = "") {
    const hsize_t n = data.size();
    H5::DataSet ds;
    if (g.nameExists(name)) {
        ds = g.openDataSet(name);
    } else {
        ds = g.createDataSet(name, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(1, &n),
                             dataset_plist());
        if (!units.empty()) set_attr(ds, "units", units);
    }
    if (n > 0) ds.write(data.data(), H5::PredType::NATIVE_DOUBLE);
}

// An append-only, chunked, compressed dataset of rows of `width` values.
class Series {
  public:
    Series() = default;
    Series(H5::Group& g, const std::string& name, const H5::PredType& file_type, hsize_t width,
           const std::string& units, hsize_t max_rows = 256) {
        width_ = width;
        const int rank = width == 0 ? 1 : 2;
        hsize_t dims[2] = {0, width}, maxdims[2] = {H5S_UNLIMITED, width};
        // At most 4096 rows and 64 Ki values per chunk; `max_rows` caps that further.
        const hsize_t chunk_rows = std::max<hsize_t>(
            1, std::min<hsize_t>({4096, 65536 / std::max<hsize_t>(width, 1), max_rows}));
        hsize_t chunk[2] = {chunk_rows, std::max<hsize_t>(1, std::min<hsize_t>(width, 65536))};
        H5::DSetCreatPropList p = dataset_plist();
        p.setChunk(rank, chunk);
        p.setShuffle();
        // Level 1: trajectory frames wrote 1.4-1.6 times as fast as at level 4, for 1 %
        // more bytes (Output/trajectory_*, 10^5 particles; zlib had 3/4 of its samples).
        p.setDeflate(1);
        ds_ = g.createDataSet(name, file_type, H5::DataSpace(rank, dims, maxdims), p);
        if (!units.empty()) set_attr(ds_, "units", units);
    }
    template <class T>
    void append(const std::vector<T>& rows, const H5::PredType& mem_type) {
        const hsize_t w = std::max<hsize_t>(width_, 1);
        const hsize_t add = rows.size() / w;
        if (add == 0) return;
        const int rank = width_ == 0 ? 1 : 2;
        hsize_t new_dims[2] = {rows_ + add, width_};
        ds_.extend(new_dims);
        H5::DataSpace file_space = ds_.getSpace();
        hsize_t start[2] = {rows_, 0}, count[2] = {add, width_};
        file_space.selectHyperslab(H5S_SELECT_SET, count, start);
        H5::DataSpace mem_space(rank, count);
        ds_.write(rows.data(), mem_type, mem_space, file_space);
        rows_ += add;
    }
    H5::DataSet& dataset() { return ds_; }
    hsize_t rows() const { return rows_; }

  private:
    H5::DataSet ds_;
    hsize_t width_ = 0, rows_ = 0;
};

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

std::vector<double> optional_to_nan(const std::vector<std::optional<double>>& v) {
    std::vector<double> out(v.size());
    for (std::size_t k = 0; k < v.size(); ++k) out[k] = v[k] ? *v[k] : std::nan("");
    return out;
}

}  // namespace

struct RunFileWriter::Impl {
    std::chrono::steady_clock::time_point last_block_flush{};
    std::uint64_t blocks_flushed = 0;
    H5::H5File file;
    H5::Group traj, events, stats, blocks, hops;
    Series t, x, y, u, v;
    Series ev_t, ev_kind, ev_i, ev_j, ev_x, ev_y;
    Series blk_pdf, blk_u, blk_mean_u, blk_transport, blk_collisions;
    Series hop_h, hop_l, hop_d, seq_hops;
    std::size_t hops_written = 0, sequences_written = 0;
    // Buffers, written between blocks by this (the main) thread.
    std::vector<double> bt, bx, by, bu, bv;
    std::vector<float> fx, fy, fu, fv;
    std::vector<double> be_t, be_x, be_y;
    std::vector<std::uint8_t> be_kind;
    std::vector<std::int32_t> be_i, be_j;
    std::vector<int> subset;             // output particles (all when empty)
    std::vector<std::uint8_t> event_of;  // 1 for particles whose events are logged
    Scene scene;
    std::size_t n = 0;
    double length = 0;
    bool float32 = false;

    void flush_buffers() {
        if (!bt.empty()) {
            t.append(bt, H5::PredType::NATIVE_DOUBLE);
            if (float32) {
                x.append(fx, H5::PredType::NATIVE_FLOAT);
                y.append(fy, H5::PredType::NATIVE_FLOAT);
                u.append(fu, H5::PredType::NATIVE_FLOAT);
                v.append(fv, H5::PredType::NATIVE_FLOAT);
            } else {
                x.append(bx, H5::PredType::NATIVE_DOUBLE);
                y.append(by, H5::PredType::NATIVE_DOUBLE);
                u.append(bu, H5::PredType::NATIVE_DOUBLE);
                v.append(bv, H5::PredType::NATIVE_DOUBLE);
            }
            for (auto* b : {&bt, &bx, &by, &bu, &bv}) b->clear();
            for (auto* b : {&fx, &fy, &fu, &fv}) b->clear();
        }
        if (!be_t.empty()) {
            ev_t.append(be_t, H5::PredType::NATIVE_DOUBLE);
            ev_kind.append(be_kind, H5::PredType::NATIVE_UINT8);
            ev_i.append(be_i, H5::PredType::NATIVE_INT32);
            ev_j.append(be_j, H5::PredType::NATIVE_INT32);
            ev_x.append(be_x, H5::PredType::NATIVE_DOUBLE);
            ev_y.append(be_y, H5::PredType::NATIVE_DOUBLE);
            for (auto* b : {&be_t, &be_x, &be_y}) b->clear();
            be_kind.clear();
            be_i.clear();
            be_j.clear();
        }
    }

    void write_stats(const Statistics& st) {
        const Summary sum = st.cumulative();
        put(stats, "y_over_d", st.bin_centres_d());
        put(stats, "existence_pdf", sum.existence_pdf);
        put(stats, "existence_pdf_stderr", st.pdf_stderr());
        put(stats, "u_over_ustar", optional_to_nan(sum.u_over_ustar));
        put(stats, "u_over_ustar_stderr", st.u_over_ustar_stderr());
        put(stats, "u_mean", sum.u_mean, "m/s");
        put(stats, "collision_rate", sum.collision_rate, "1/(s m)");
        put(stats, "momentum_flux_up", sum.momentum_flux, "N/m");
        set_attr(stats, "mean_u_m_s", sum.mean_u);
        set_attr(stats, "mean_u_stderr_m_s", st.mean_u_stderr());
        set_attr(stats, "mean_u_over_ustar",
                 scene.flow.u_star > 0 ? sum.mean_u / scene.flow.u_star : std::nan(""));
        set_attr(stats, "mean_hop_height_over_d", sum.mean_hop_height_d);
        set_attr(stats, "mean_hop_length_over_d", sum.mean_hop_length_d);
        set_attr(stats, "mean_hop_duration_s", sum.mean_hop_duration_s);
        set_attr(stats, "hops_per_sequence", sum.hops_per_sequence);
        set_attr_int(stats, "hops", std::int64_t(sum.hops));
        set_attr(stats, "transport_rate_m2_s",
                 scene.mode == Mode::group ? sum.transport_rate : std::nan(""));
        set_attr(stats, "collisions_per_second", sum.collisions_per_second);
        set_attr(stats, "overflow_fraction", sum.overflow_fraction);
        set_attr(stats, "duration_s", sum.duration);
        set_attr_int(stats, "blocks", std::int64_t(st.blocks().size()));
        set_attr(stats, "last_change", st.last_change());

        const auto& all = st.blocks();
        for (std::size_t b = blk_mean_u.rows(); b < all.size(); ++b) {
            blk_pdf.append(all[b].existence_pdf, H5::PredType::NATIVE_DOUBLE);
            blk_u.append(optional_to_nan(all[b].u_over_ustar), H5::PredType::NATIVE_DOUBLE);
            blk_mean_u.append(std::vector<double>{all[b].mean_u}, H5::PredType::NATIVE_DOUBLE);
            blk_transport.append(std::vector<double>{all[b].transport_rate},
                                 H5::PredType::NATIVE_DOUBLE);
            blk_collisions.append(std::vector<double>{all[b].collisions_per_second},
                                  H5::PredType::NATIVE_DOUBLE);
        }
        const auto& hl = st.hops();
        if (hl.size() > hops_written) {
            std::vector<double> h, l, d;
            for (std::size_t k = hops_written; k < hl.size(); ++k) {
                h.push_back(hl[k].height_d);
                l.push_back(hl[k].length_d);
                d.push_back(hl[k].duration_s);
            }
            hop_h.append(h, H5::PredType::NATIVE_DOUBLE);
            hop_l.append(l, H5::PredType::NATIVE_DOUBLE);
            hop_d.append(d, H5::PredType::NATIVE_DOUBLE);
            hops_written = hl.size();
        }
        const auto seq = st.hops_per_sequence();
        if (seq.size() > sequences_written) {
            seq_hops.append(
                std::vector<double>(seq.begin() + std::ptrdiff_t(sequences_written), seq.end()),
                H5::PredType::NATIVE_DOUBLE);
            sequences_written = seq.size();
        }
    }
};

RunFileWriter::RunFileWriter(const std::string& final_path)
    : impl_(std::make_unique<Impl>()), final_path_(final_path), part_path_(final_path + ".part") {
    namespace fs = std::filesystem;
    const fs::path dir = fs::path(final_path).parent_path();
    if (!dir.empty() && !fs::is_directory(dir))
        throw InputError(fmt::format("{}: cannot write the run file: '{}' {}", final_path,
                                     dir.string(),
                                     fs::exists(dir) ? "is not a directory" : "does not exist"));
    if (fs::exists(final_path) && !fs::is_regular_file(final_path))
        throw InputError(
            fmt::format("{}: exists and is not a regular file; not replacing it", final_path));
    std::error_code ec;
    fs::remove(final_path, ec);  // never leave an old result under the target name
    H5::Exception::dontPrint();
    try {
        H5::FileCreatPropList fcpl;
        H5Pset_obj_track_times(fcpl.getId(), false);
        // Freed file space is never reused: a compressed chunk rewritten at a block moves,
        // and reusing its old place would overwrite what the last flush points to, so a
        // run killed during a flush would leave a .part with unreadable chunks.
        H5Pset_file_space_strategy(fcpl.getId(), H5F_FSPACE_STRATEGY_NONE, false, 1);
        impl_->file = H5::H5File(part_path_, H5F_ACC_TRUNC, fcpl);
    } catch (const H5::Exception&) {
        throw InputError(
            fmt::format("{}: cannot write the run file here (permission or path)", part_path_));
    }
    set_attr(impl_->file, "schema", std::string(kRunSchema));
    set_attr(impl_->file, "code_version", std::string(BEDLOAD_VERSION));
    set_attr_flag(impl_->file, "complete", false);
    set_attr(impl_->file, "status", std::string("running"));
    impl_->file.flush(H5F_SCOPE_GLOBAL);
}

RunFileWriter::~RunFileWriter() {
    try {
        if (!finished_) {  // the run stopped before finish(): say why in the .part
            const bool interrupted = interrupt_ && interrupt_->load();
            set_attr(impl_->file, "status", std::string(interrupted ? "interrupted" : "failed"));
            if (!interrupted && !failure_.empty()) set_attr(impl_->file, "failure", failure_);
            impl_->file.flush(H5F_SCOPE_GLOBAL);
        }
        impl_->file.close();
    } catch (...) {
    }
}

void RunFileWriter::begin(const Scene& sc, std::size_t n, std::optional<double> length,
                          const Prerun* prerun, const Derived& derived) {
    Impl& m = *impl_;
    m.scene = sc;
    m.n = n;
    m.length = length.value_or(0.0);
    m.float32 = sc.output.float32;
    set_attr(m.file, "mode", to_string(sc.mode));
    set_attr(m.file, "scene_name", sc.name);
    {
        H5::StrType st = string_type();
        H5::DataSet ds =
            m.file.createDataSet("scene", st, H5::DataSpace(H5S_SCALAR), dataset_plist());
        const std::string yaml = emit_scene(sc);
        const char* c = yaml.c_str();
        ds.write(&c, st);
        set_attr(ds, "format",
                 std::string("YAML: the effective scene (bedload run RUN.h5 re-runs it)"));
    }
    H5::Group run = make_group(m.file, "run");
    set_attr_int(run, "N", std::int64_t(n));
    set_attr(run, "L_m", length ? *length : std::nan(""));
    set_attr(run, "dt_s", sc.numerics.dt);
    set_attr_int(run, "seed", std::int64_t(sc.run.seed));
    std::string effects;
    for (const auto& e : sc.effects.names()) effects += (effects.empty() ? "" : ",") + e;
    set_attr(run, "effects", effects);
    set_attr(run, "integrator", to_string(sc.numerics.integrator));
    set_attr(run, "collision_timing", to_string(sc.numerics.collision_timing));
    set_attr(run, "tau_star", derived.tau_star);
    set_attr(run, "mpm_rate_m2_s", derived.mpm_rate);
    set_attr(run, "settling_speed_m_s", derived.settling_speed);
    set_attr(run, "relaxation_time_s", derived.relaxation_time);
    set_attr(run, "stop_speed_m_s", derived.stop_speed);
    set_attr(run, "u_star_m_s", sc.flow.u_star);
    set_attr(run, "diameter_m", sc.sediment.diameter);

    m.subset = sc.output.particles;
    if (m.subset.empty())
        for (std::size_t i = 0; i < n; ++i) m.subset.push_back(int(i));
    m.event_of.assign(n, sc.output.events_particles.empty() ? 1 : 0);
    for (int id : sc.output.events_particles)
        if (std::size_t(id) < n) m.event_of[std::size_t(id)] = 1;

    m.traj = make_group(m.file, "trajectories");
    const hsize_t w = m.subset.size();
    const auto& ft = m.float32 ? H5::PredType::NATIVE_FLOAT : H5::PredType::NATIVE_DOUBLE;
    const hsize_t rows = trajectory_chunk_rows(sc, w);
    m.t = Series(m.traj, "t", H5::PredType::NATIVE_DOUBLE, 0, "s", rows);
    m.x = Series(m.traj, "x", ft, w, "m", rows);
    m.y = Series(m.traj, "y", ft, w, "m", rows);
    m.u = Series(m.traj, "u", ft, w, "m/s", rows);
    m.v = Series(m.traj, "v", ft, w, "m/s", rows);
    set_attr(m.x.dataset(), "L_m", length ? *length : std::nan(""));
    set_attr(m.x.dataset(), "wrapped", std::string(length ? "x in [0, L)" : "not wrapped"));
    {
        const hsize_t nn = m.subset.size();
        H5::DataSet ids = m.traj.createDataSet("particles", H5::PredType::NATIVE_INT32,
                                               H5::DataSpace(1, &nn), dataset_plist());
        ids.write(m.subset.data(), H5::PredType::NATIVE_INT);
    }
    set_attr_int(m.traj, "stride_steps", sc.run.output_stride);

    m.events = make_group(m.file, "events");
    set_attr(m.events, "kinds", std::string(kEventKindNames));
    m.ev_t = Series(m.events, "t", H5::PredType::NATIVE_DOUBLE, 0, "s");
    m.ev_kind = Series(m.events, "kind", H5::PredType::NATIVE_UINT8, 0, "");
    m.ev_i = Series(m.events, "i", H5::PredType::NATIVE_INT32, 0, "");
    m.ev_j = Series(m.events, "j", H5::PredType::NATIVE_INT32, 0, "");
    m.ev_x = Series(m.events, "x", H5::PredType::NATIVE_DOUBLE, 0, "m");
    m.ev_y = Series(m.events, "y", H5::PredType::NATIVE_DOUBLE, 0, "m");

    m.stats = make_group(m.file, "stats");
    m.blocks = make_group(m.stats, "blocks");
    m.hops = make_group(m.stats, "hops");
    Statistics probe(sc, 1.0, 1, 1.0);
    const hsize_t bins = probe.bins();
    // One row per block and one row per chunk: a chunk is written once, never rewritten.
    m.blk_pdf = Series(m.blocks, "existence_pdf", H5::PredType::NATIVE_DOUBLE, bins, "", 1);
    m.blk_u = Series(m.blocks, "u_over_ustar", H5::PredType::NATIVE_DOUBLE, bins, "", 1);
    m.blk_mean_u = Series(m.blocks, "mean_u", H5::PredType::NATIVE_DOUBLE, 0, "m/s", 1);
    m.blk_transport =
        Series(m.blocks, "transport_rate", H5::PredType::NATIVE_DOUBLE, 0, "m^2/s", 1);
    m.blk_collisions =
        Series(m.blocks, "collisions_per_second", H5::PredType::NATIVE_DOUBLE, 0, "1/s", 1);
    m.hop_h = Series(m.hops, "height_over_d", H5::PredType::NATIVE_DOUBLE, 0, "");
    m.hop_l = Series(m.hops, "length_over_d", H5::PredType::NATIVE_DOUBLE, 0, "");
    m.hop_d = Series(m.hops, "duration_s", H5::PredType::NATIVE_DOUBLE, 0, "s");
    m.seq_hops = Series(m.hops, "hops_per_sequence", H5::PredType::NATIVE_DOUBLE, 0, "");

    if (prerun) {
        H5::Group pg = make_group(m.file, "prerun");
        put(pg, "y_over_d", probe.bin_centres_d());
        put(pg, "existence_pdf", prerun->summary.existence_pdf);
        put(pg, "existence_pdf_stderr", prerun->pdf_stderr);
        put(pg, "u_over_ustar", optional_to_nan(prerun->summary.u_over_ustar));
        put(pg, "u_over_ustar_stderr", prerun->u_over_ustar_stderr);
        set_attr(pg, "mean_u_m_s", prerun->mean_u);
        set_attr(pg, "simulated_s", prerun->simulated);
        set_attr_flag(pg, "converged", prerun->converged);
    }
    m.file.flush(H5F_SCOPE_GLOBAL);
}

void RunFileWriter::frame(double t, const ParticleArrays& s) {
    Impl& m = *impl_;
    const auto& out = m.scene.output;
    if (!out.trajectories) return;
    if (out.t_start && t < *out.t_start - 1e-12) return;
    if (out.t_stop && t > *out.t_stop + 1e-12) return;
    m.bt.push_back(t);
    for (int id : m.subset) {
        const auto i = std::size_t(s.slot_of_id[std::size_t(id)]);  // storage_order.hpp
        if (m.float32) {
            m.fx.push_back(float(s.x[i]));
            m.fy.push_back(float(s.y[i]));
            m.fu.push_back(float(s.u[i]));
            m.fv.push_back(float(s.v[i]));
        } else {
            m.bx.push_back(s.x[i]);
            m.by.push_back(s.y[i]);
            m.bu.push_back(s.u[i]);
            m.bv.push_back(s.v[i]);
        }
    }
    if (m.bx.size() + m.fx.size() > (std::size_t(1) << 24)) m.flush_buffers();
}

void RunFileWriter::events(const std::vector<Event>& step_events) {
    Impl& m = *impl_;
    const auto& out = m.scene.output;
    if (!out.events) return;
    for (const Event& ev : step_events) {
        if (out.events_t_start && ev.t < *out.events_t_start) continue;
        if (out.events_t_stop && ev.t > *out.events_t_stop) continue;
        const bool listed =
            m.event_of[std::size_t(ev.i)] || (ev.j >= 0 && m.event_of[std::size_t(ev.j)]);
        if (!listed) continue;
        double x = ev.x;
        if (m.length > 0) x -= m.length * std::floor(x / m.length);
        m.be_t.push_back(ev.t);
        m.be_kind.push_back(std::uint8_t(ev.kind));
        m.be_i.push_back(ev.i);
        m.be_j.push_back(ev.j);
        m.be_x.push_back(x);
        m.be_y.push_back(ev.y);
    }
    if (m.be_t.size() > (std::size_t(1) << 22)) m.flush_buffers();
}

void RunFileWriter::block(const Statistics& stats, std::uint64_t steps) {
    Impl& m = *impl_;
    // At most one flush a second of wall time (the first block always): a fast run
    // would otherwise spend much of its time flushing, the one moment a SIGKILL can
    // leave the .part unreadable. What is not flushed stays in the buffers.
    const auto now = std::chrono::steady_clock::now();
    if (m.blocks_flushed > 0 && now - m.last_block_flush < std::chrono::seconds(1)) return;
    m.flush_buffers();
    m.write_stats(stats);
    set_attr_int(m.file, "steps_written", std::int64_t(steps));
    m.file.flush(H5F_SCOPE_GLOBAL);
    m.last_block_flush = std::chrono::steady_clock::now();
    ++m.blocks_flushed;
}

void RunFileWriter::flush() {
    impl_->flush_buffers();
    impl_->file.flush(H5F_SCOPE_GLOBAL);
}

void RunFileWriter::finish(const RunOutcome& o, const Statistics& stats) {
    Impl& m = *impl_;
    m.flush_buffers();
    m.write_stats(stats);
    const double d = o.effective.sediment.diameter;
    H5::Group run = m.file.openGroup("run");
    set_attr(run, "t_end_s", o.simulated);
    set_attr_int(run, "steps", std::int64_t(o.steps));
    set_attr_flag(m.file, "converged", o.converged);

    H5::Group counts =
        m.file.nameExists("counts") ? m.file.openGroup("counts") : make_group(m.file, "counts");
    set_attr_int(counts, "bed_impacts", std::int64_t(o.counters.bed_impacts));
    set_attr_int(counts, "particle_collisions", std::int64_t(o.counters.particle_collisions));
    set_attr_int(counts, "stops", std::int64_t(o.counters.stops));
    set_attr_int(counts, "elastic_fallbacks", std::int64_t(o.counters.elastic_fallbacks));
    set_attr_int(counts, "relaunches", std::int64_t(o.counters.relaunches));
    set_attr_int(counts, "relaunch_waits", std::int64_t(o.counters.relaunch_waits));
    set_attr_int(counts, "pinned", std::int64_t(o.counters.pinned));

    H5::Group checks =
        m.file.nameExists("checks") ? m.file.openGroup("checks") : make_group(m.file, "checks");
    set_attr_int(checks, "nan_count", std::int64_t(o.nan_count));
    set_attr(checks, "max_overlap_over_d", o.counters.max_overlap / d);
    set_attr(checks, "max_momentum_error", o.counters.max_momentum_error);
    set_attr_int(checks, "energy_gains", std::int64_t(o.counters.energy_gains));
    set_attr(checks, "max_relative_energy_gain", o.counters.max_relative_energy_gain);
    set_attr_int(checks, "max_events_in_step", std::int64_t(o.counters.max_events_in_step));

    H5::Group timing =
        m.file.nameExists("timing") ? m.file.openGroup("timing") : make_group(m.file, "timing");
    set_attr(timing, "wall_s", o.times.wall);
    set_attr(timing, "prerun_s", o.times.prerun);
    set_attr(timing, "forces_integration_s", o.times.forces_integration);
    set_attr(timing, "bed_contacts_s", o.times.bed_contacts);
    set_attr(timing, "pair_contacts_s", o.times.pair_contacts);
    set_attr(timing, "statistics_s", o.times.statistics);
    set_attr(timing, "output_s", o.times.output);

    const bool interrupted = !o.complete && interrupt_ && interrupt_->load();
    const std::string status = o.complete                        ? "complete"
                               : interrupted || failure_.empty() ? "interrupted"
                                                                 : "failed";
    set_attr(m.file, "status", status);
    if (status == "failed") set_attr(m.file, "failure", failure_);
    set_attr_flag(m.file, "complete", o.complete);
    m.file.flush(H5F_SCOPE_GLOBAL);
    m.file.close();
    finished_ = true;
    if (o.complete) std::filesystem::rename(part_path_, final_path_);
}

// ---- reading ----

RunFileReader::RunFileReader(const std::string& path) : path_(path) {
    H5::Exception::dontPrint();
    if (!std::filesystem::exists(path)) throw InputError(fmt::format("{}: no such file", path));
    try {
        file_ = H5::H5File(path, H5F_ACC_RDONLY);
    } catch (const H5::Exception&) {
        throw InputError(fmt::format("{}: not an HDF5 file", path));
    }
    std::string schema;
    try {
        schema = attr_string("/", "schema");
    } catch (const std::exception&) {
    }
    if (schema != kRunSchema)
        throw InputError(
            fmt::format("{}: not a bedload run file (no schema '{}')", path, kRunSchema));
}

bool RunFileReader::has(const std::string& p) {
    return H5Lexists(file_.getId(), p.c_str(), H5P_DEFAULT) > 0 &&
           H5Oexists_by_name(file_.getId(), p.c_str(), H5P_DEFAULT) > 0;
}

bool RunFileReader::has_attr(const std::string& obj, const std::string& name) {
    if (obj != "/" && !has(obj)) return false;
    return H5Aexists_by_name(file_.getId(), obj.c_str(), name.c_str(), H5P_DEFAULT) > 0;
}

namespace {
H5::Attribute open_attr(H5::H5File& f, const std::string& obj, const std::string& name) {
    hid_t id = H5Aopen_by_name(f.getId(), obj.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
    if (id < 0) throw std::runtime_error("missing attribute " + obj + "@" + name);
    H5::Attribute a(id);  // takes its own reference to the id
    H5Aclose(id);
    return a;
}
}  // namespace

double RunFileReader::attr_double(const std::string& obj, const std::string& name) {
    H5::Attribute a = open_attr(file_, obj, name);
    double v = 0;
    a.read(H5::PredType::NATIVE_DOUBLE, &v);
    return v;
}
std::int64_t RunFileReader::attr_int(const std::string& obj, const std::string& name) {
    H5::Attribute a = open_attr(file_, obj, name);
    std::int64_t v = 0;
    a.read(H5::PredType::NATIVE_INT64, &v);
    return v;
}
std::string RunFileReader::attr_string(const std::string& obj, const std::string& name) {
    H5::Attribute a = open_attr(file_, obj, name);
    std::string v;
    a.read(a.getStrType(), v);
    return v;
}
std::vector<std::string> RunFileReader::attr_names(const std::string& obj) {
    std::vector<std::string> names;
    H5::Group g = file_.openGroup(obj);
    for (int k = 0; k < g.getNumAttrs(); ++k)
        names.push_back(g.openAttribute(std::uint32_t(k)).getName());
    return names;
}

std::string RunFileReader::scene_yaml() {
    if (!has("/scene")) throw InputError(fmt::format("{}: the run file holds no scene", path_));
    H5::DataSet ds = file_.openDataSet("scene");
    std::string text;
    ds.read(text, ds.getStrType());
    return text;
}

bool RunFileReader::complete() {
    return has_attr("/", "complete") && attr_int("/", "complete") != 0;
}
std::string RunFileReader::status() {
    return has_attr("/", "status") ? attr_string("/", "status") : "unknown";
}

std::vector<std::size_t> RunFileReader::shape(const std::string& p) {
    H5::DataSet ds = file_.openDataSet(p);
    H5::DataSpace sp = ds.getSpace();
    std::vector<hsize_t> dims(std::size_t(sp.getSimpleExtentNdims()));
    sp.getSimpleExtentDims(dims.data());
    return std::vector<std::size_t>(dims.begin(), dims.end());
}

std::vector<double> RunFileReader::doubles(const std::string& p) {
    H5::DataSet ds = file_.openDataSet(p);
    const auto n = std::size_t(ds.getSpace().getSimpleExtentNpoints());
    std::vector<double> out(n);
    if (n) ds.read(out.data(), H5::PredType::NATIVE_DOUBLE);
    return out;
}
std::vector<std::int64_t> RunFileReader::integers(const std::string& p) {
    H5::DataSet ds = file_.openDataSet(p);
    const auto n = std::size_t(ds.getSpace().getSimpleExtentNpoints());
    std::vector<std::int64_t> out(n);
    if (n) ds.read(out.data(), H5::PredType::NATIVE_INT64);
    return out;
}

Trajectories RunFileReader::trajectories(double t0, double t1) {
    Trajectories out;
    if (!has("/trajectories/t")) return out;
    const auto t_all = doubles("/trajectories/t");
    std::size_t first = 0;
    while (first < t_all.size() && t_all[first] < t0) ++first;
    std::size_t last = first;
    while (last < t_all.size() && t_all[last] <= t1) ++last;
    out.t.assign(t_all.begin() + std::ptrdiff_t(first), t_all.begin() + std::ptrdiff_t(last));
    for (auto id : integers("/trajectories/particles")) out.particles.push_back(int(id));
    const hsize_t rows = last - first, cols = out.particles.size();
    if (rows == 0 || cols == 0) return out;
    auto read = [&](const char* name, std::vector<double>& dst) {
        H5::DataSet ds = file_.openDataSet(std::string("/trajectories/") + name);
        H5::DataSpace fs = ds.getSpace();
        hsize_t start[2] = {first, 0}, count[2] = {rows, cols};
        fs.selectHyperslab(H5S_SELECT_SET, count, start);
        H5::DataSpace ms(2, count);
        dst.resize(rows * cols);
        ds.read(dst.data(), H5::PredType::NATIVE_DOUBLE, ms, fs);
    };
    read("x", out.x);
    read("y", out.y);
    read("u", out.u);
    read("v", out.v);
    return out;
}

EventLog RunFileReader::events() {
    EventLog log;
    if (!has("/events/t")) return log;
    log.t = doubles("/events/t");
    log.x = doubles("/events/x");
    log.y = doubles("/events/y");
    for (auto k : integers("/events/kind")) log.kind.push_back(std::uint8_t(k));
    for (auto k : integers("/events/i")) log.i.push_back(std::int32_t(k));
    for (auto k : integers("/events/j")) log.j.push_back(std::int32_t(k));
    return log;
}

}  // namespace bedload
