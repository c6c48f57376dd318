#include "render/video.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

#include "core/scene.hpp"

extern char** environ;

namespace bedload::render {

std::string find_ffmpeg() {
    const char* path = std::getenv("PATH");
    std::string dirs = path ? path : "";
    std::size_t start = 0;
    while (start <= dirs.size()) {
        std::size_t end = dirs.find(':', start);
        if (end == std::string::npos) end = dirs.size();
        const std::string dir = end > start ? dirs.substr(start, end - start) : std::string(".");
        const std::string candidate = dir + "/ffmpeg";
        struct stat st {};
        if (!dirs.empty() && stat(candidate.c_str(), &st) == 0 && S_ISREG(st.st_mode) &&
            access(candidate.c_str(), X_OK) == 0)
            return candidate;
        start = end + 1;
    }
    throw InputError(
        "ffmpeg not found on PATH; install the Debian package 'ffmpeg' (apt-get install ffmpeg)");
}

namespace {
std::string last_line(const std::string& path) {
    std::ifstream in(path);
    std::string line, last;
    while (std::getline(in, line))
        if (!line.empty()) last = line;
    return last;
}
}  // namespace

VideoEncoder::VideoEncoder(VideoFormat format, const std::string& path, int width, int height,
                           double fps)
    : format_(format), width_(width), height_(height), out_(path), log_(path + ".part.log") {
    const std::string ffmpeg = find_ffmpeg();
    check_writable(path);
    if (format == VideoFormat::mp4 && (width % 2 || height % 2))
        throw InputError(fmt::format("{}: H.264 (yuv420p) needs an even frame size, not {}x{}",
                                     path, width, height));
    std::vector<std::string> args = {ffmpeg,
                                     "-hide_banner",
                                     "-loglevel",
                                     "error",
                                     "-nostats",
                                     "-f",
                                     "rawvideo",
                                     "-pix_fmt",
                                     "rgb24",
                                     "-video_size",
                                     fmt::format("{}x{}", width, height),
                                     "-framerate",
                                     fmt::format("{}", fps),
                                     "-i",
                                     "pipe:0",
                                     "-an"};
    if (format == VideoFormat::mp4) {
        // BT.709 limited range, tagged, so that players show the colours as rendered.
        for (const char* a : {"-vf",
                              "scale=out_color_matrix=bt709:out_range=tv,format=yuv420p",
                              "-c:v",
                              "libx264",
                              "-preset",
                              "veryfast",
                              "-tune",
                              "animation",
                              "-crf",
                              "20",
                              "-colorspace",
                              "bt709",
                              "-color_primaries",
                              "bt709",
                              "-color_trc",
                              "bt709",
                              "-color_range",
                              "tv",
                              "-movflags",
                              "+faststart",
                              "-map_metadata",
                              "-1",
                              "-fflags",
                              "+bitexact",
                              "-flags:v",
                              "+bitexact",
                              "-f",
                              "mp4"})
            args.emplace_back(a);
    } else {
        // One palette per frame: streams without holding the whole movie in memory.
        for (const char* a :
             {"-vf", "split[a][b];[a]palettegen=stats_mode=single[p];[b][p]paletteuse=new=1",
              "-loop", "0", "-f", "gif"})
            args.emplace_back(a);
    }
    args.push_back("-y");
    args.push_back(out_.part());

    int fds[2];
    if (pipe(fds) != 0) throw std::runtime_error("cannot create a pipe to ffmpeg");
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, fds[0], 0);
    posix_spawn_file_actions_addclose(&actions, fds[0]);
    posix_spawn_file_actions_addclose(&actions, fds[1]);
    posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 2, log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const int rc = posix_spawn(&pid_, ffmpeg.c_str(), &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    close(fds[0]);
    if (rc != 0) {
        close(fds[1]);
        pid_ = -1;
        throw std::runtime_error(fmt::format("cannot start {}: {}", ffmpeg, std::strerror(rc)));
    }
    pipe_ = fds[1];
    // A dying ffmpeg must surface as an error from write(), not kill us with SIGPIPE.
    signal(SIGPIPE, SIG_IGN);
}

VideoEncoder::~VideoEncoder() {
    if (pipe_ >= 0) close(pipe_);
    if (pid_ > 0) {
        kill(pid_, SIGTERM);
        int status = 0;
        waitpid(pid_, &status, 0);
    }
    std::error_code ec;
    std::filesystem::remove(log_, ec);
}

int VideoEncoder::wait() {
    int status = 0;
    while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

void VideoEncoder::fail(const std::string& what) {
    if (pipe_ >= 0) close(pipe_);
    pipe_ = -1;
    if (pid_ > 0) wait();
    const std::string reason = last_line(log_);
    throw std::runtime_error(
        fmt::format("{}: ffmpeg {}{}", out_.path(), what, reason.empty() ? "" : ": " + reason));
}

void VideoEncoder::write(const Image& frame) {
    if (frame.width != width_ || frame.height != height_)
        throw std::logic_error("video frame of the wrong size");
    const auto* p = frame.rgb.data();
    std::size_t left = frame.rgb.size();
    while (left > 0) {
        const ssize_t n = ::write(pipe_, p, left);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) fail("stopped reading frames");
        p += n;
        left -= std::size_t(n);
    }
    ++frames_;
}

void VideoEncoder::finish() {
    close(pipe_);
    pipe_ = -1;
    const int status = wait();
    if (status != 0) {
        const std::string reason = last_line(log_);
        throw std::runtime_error(fmt::format("{}: ffmpeg exited with status {}{}", out_.path(),
                                             status, reason.empty() ? "" : ": " + reason));
    }
    out_.commit();
}

}  // namespace bedload::render
