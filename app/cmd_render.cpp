// bedload render RUN.h5 --strip PNG [--movie MP4] [--gif GIF] [--frame PNG --time T] [options]
// Options default to the run's stored `render:` section; each flag overrides one key.
#include <fmt/format.h>

#include "app/commands.hpp"
#include "render/render.hpp"

namespace bedload::app {

namespace {
struct RenderCli {
    render::RenderJob job;
    std::vector<std::string> sets;
    std::string view;
    bool arrows = false, no_arrows = false;
    // Flags that override `render.<key>`; the stored scene's parser checks their values.
    std::vector<std::pair<std::string, std::string>> keys;
};

// The render key a flag overrides: --movie-start -> movie_start, --speed-max -> speed_max_ustar.
std::string render_key(const std::string& flag) {
    std::string key = flag;
    for (char& c : key)
        if (c == '-') c = '_';
    return key == "speed_max" ? "speed_max_ustar" : key;
}

std::pair<double, double> parse_view(const std::string& text) {
    const auto comma = text.find(',');
    try {
        if (comma == std::string::npos) throw std::invalid_argument(text);
        std::size_t used = 0;
        const double a = std::stod(text.substr(0, comma), &used);
        if (used != comma) throw std::invalid_argument(text);
        const std::string rest = text.substr(comma + 1);
        const double b = std::stod(rest, &used);
        if (used != rest.size()) throw std::invalid_argument(text);
        return {a, b};
    } catch (const std::exception&) {
        throw InputError(fmt::format("--view '{}': expected X0,X1 in metres", text));
    }
}
}  // namespace

void register_render(CLI::App& app) {
    auto cli = std::make_shared<RenderCli>();
    CLI::App* cmd = app.add_subcommand(
        "render",
        "Draw a run file: the snapshot strip (fig. 6), single frames and movies; no re-run needed");
    cmd->add_option("run", cli->job.run, "RUN.h5")->required();
    cmd->add_option("--strip", cli->job.strip, "write the snapshot strip (PNG)");
    cmd->add_option("--movie", cli->job.movie,
                    "write the movie (MP4, H.264); poster.png goes beside it");
    cmd->add_option("--gif", cli->job.gif, "write the movie as an animated GIF");
    cmd->add_option("--poster", cli->job.poster,
                    "the poster frame (PNG; default: poster.png beside the movie)");
    cmd->add_option("--frame", cli->job.frame, "write one frame (PNG) at --time");
    cmd->add_option("--time", cli->job.time,
                    "the single frame's simulated time [s] (nearest stored frame)");
    cmd->add_flag("--publication", cli->job.options.publication,
                  "publication mode for PNGs: 3x the pixels, 2x2 supersampling, 600 dpi");
    cmd->add_option("--view", cli->view,
                    "the x range shown, X0,X1 [m] (default: the whole domain)");
    cli->keys = {{"frames", ""},      {"interval", ""},   {"start", ""},       {"width", ""},
                 {"height", ""},      {"color-by", ""},   {"trails", ""},      {"fps", ""},
                 {"movie-start", ""}, {"movie-stop", ""}, {"movie-width", ""}, {"movie-height", ""},
                 {"movie-speed", ""}, {"speed-max", ""}};
    const std::vector<std::string> help = {
        "strip frames (1-52, lettered A, B, ...)",
        "time between strip frames [s]",
        "the first strip frame's time [s], or auto (the run's last frames)",
        "strip and single-frame width [px]",
        "height of one frame [px], or auto (fits the layer)",
        "particle colour: speed (viridis) or id",
        "past stored positions drawn behind each particle",
        "movie frames per second",
        "movie start [s], or auto",
        "movie stop [s], or auto (the run's end)",
        "movie width [px] (even)",
        "movie height [px] (even)",
        "simulated seconds per second of video",
        "top of the speed colour scale [u*], or auto"};
    for (std::size_t k = 0; k < cli->keys.size(); ++k)
        cmd->add_option("--" + cli->keys[k].first, cli->keys[k].second, help[k]);
    cmd->add_flag("--arrows", cli->arrows, "draw velocity arrows");
    cmd->add_flag("--no-arrows", cli->no_arrows, "no velocity arrows");
    cmd->add_option("--set", cli->sets, "override any render key: render.key=value");
    cmd->callback([cli]() {
        render::RenderJob job = cli->job;
        for (const auto& [flag, value] : cli->keys) {
            if (value.empty()) continue;
            job.options.overrides.push_back("render." + render_key(flag) + "=" + value);
        }
        if (cli->arrows && cli->no_arrows)
            throw InputError("--arrows and --no-arrows contradict each other");
        if (cli->arrows) job.options.overrides.push_back("render.arrows=true");
        if (cli->no_arrows) job.options.overrides.push_back("render.arrows=false");
        for (const auto& s : cli->sets) {
            if (s.rfind("render.", 0) != 0)
                throw InputError(fmt::format(
                    "--set {}: render takes only render.* keys (re-run to change others)", s));
            job.options.overrides.push_back(s);
        }
        if (!cli->view.empty()) job.options.view = parse_view(cli->view);
        auto bar = std::make_shared<ProgressBar>("render");
        job.progress = [bar](double f) { bar->update(f); };
        std::vector<std::string> written;
        try {
            written = render::run_render_job(job);
        } catch (const InputError& e) {
            // The scene parser names an override "--set render.key"; name the flag given.
            std::string message = e.what();
            for (const auto& [flag, value] : cli->keys) {
                if (value.empty()) continue;
                const std::string from = "--set render." + render_key(flag) + ":";
                if (const auto at = message.find(from); at != std::string::npos)
                    message.replace(at, from.size(), "--" + flag + ":");
            }
            throw InputError(message);
        }
        for (const auto& path : written) fmt::print("{}\n", path);
    });
}

}  // namespace bedload::app
