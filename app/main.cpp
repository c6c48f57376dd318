// bedload: simulate, render and report bed-load saltation (README.md lists the subcommands).
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string_view>

#include "app/commands.hpp"
#include "core/child_process.hpp"
#include "core/version.hpp"
#include "engine/openmp_wait.hpp"
#include "runfile/writing.hpp"

int main(int argc, char** argv) {
    // `bedload sweep` runs no simulation itself: each of its runs is a child process.
    bedload::use_short_openmp_wait(argv, !(argc > 1 && std::string_view(argv[1]) == "sweep"));
    bedload::end_with_parent_if_asked();
    CLI::App app{
        "bedload: bed-load particles as a granular material (Gotoh, Tsujimoto & Nakagawa)"};
    app.require_subcommand(1);
    app.set_version_flag("--version", std::string(bedload::code_version()));
    bedload::app::register_run(app);
    bedload::app::register_validate(app);
    bedload::app::register_inspect(app);
    bedload::app::register_study(app);
    bedload::app::register_render(app);
    bedload::app::register_report(app);
    bedload::app::register_sweep(app);
    bedload::app::register_export(app);
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        // One line, like every other failure.
        fmt::print(stderr, "bedload: {} (see bedload --help)\n", e.what());
        return 2;
    } catch (const std::exception& e) {
        fmt::print(stderr, "bedload: {}\n", e.what());
        // A run file HDF5 failed to write is left as its last flush wrote it; libhdf5
        // would crash in its shutdown on it (runfile/writing.hpp).
        if (bedload::run_writing::has_unclosed_file()) {
            std::fflush(nullptr);
            std::_Exit(1);
        }
        return 1;
    }
    return 0;
}
