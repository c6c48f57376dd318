// Helpers shared by the tests that drive the `bedload` binary and outside tools
// (h5dump, h5diff, /usr/bin/python3 with h5py) as separate processes.
#pragma once
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace bedload::test {

namespace fs = std::filesystem;

inline const std::string kBinary = BEDLOAD_BINARY;
inline const fs::path kSource = BEDLOAD_SOURCE_DIR;
// The Debian interpreter: the one on PATH may lack h5py.
inline const std::string kPython = "/usr/bin/python3";

inline std::string config(const std::string& name) {
    return (kSource / "configs" / name).string();
}

// A fresh directory under the system temp dir, removed with its contents.
class TempDir {
  public:
    TempDir() {
        std::string tmpl = (fs::temp_directory_path() / "bedload-test-XXXXXX").string();
        if (!mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
        path_ = tmpl;
    }
    ~TempDir() {
        std::error_code ec;
        fs::permissions(path_, fs::perms::owner_all, fs::perm_options::add, ec);
        fs::remove_all(path_, ec);
    }
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;

    const fs::path& path() const { return path_; }
    std::string operator/(const std::string& name) const { return (path_ / name).string(); }

  private:
    fs::path path_;
};

inline std::string read_text(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

inline void write_text(const std::string& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary);
    out << text;
    if (!out) throw std::runtime_error("cannot write " + path);
}

inline std::vector<std::string> lines_of(const std::string& text) {
    std::vector<std::string> out;
    std::stringstream ss(text);
    for (std::string line; std::getline(ss, line);) out.push_back(line);
    return out;
}

struct Result {
    int exit_code = -1;  // -1 when killed by a signal
    int signal = 0;
    std::string out, err;
};

// A child process with stdout and stderr redirected to files.
class Process {
  public:
    Process(const std::vector<std::string>& argv, const std::string& out_path,
            const std::string& err_path)
        : out_path_(out_path), err_path_(err_path) {
        // Everything the child needs is prepared before fork (only async-signal-safe calls after).
        std::vector<char*> args;
        for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
        args.push_back(nullptr);
        pid_ = fork();
        if (pid_ < 0) throw std::runtime_error("fork failed");
        if (pid_ == 0) {
            const int fo = open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
            const int fe = open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
            const int fi = open("/dev/null", O_RDONLY);
            if (fo < 0 || fe < 0 || fi < 0) _exit(127);
            dup2(fi, 0);
            dup2(fo, 1);
            dup2(fe, 2);
            execv(args[0], args.data());
            _exit(127);
        }
    }
    ~Process() {
        if (pid_ > 0 && !waited_) {
            ::kill(pid_, SIGKILL);
            waitpid(pid_, nullptr, 0);
        }
    }
    Process(const Process&) = delete;
    Process& operator=(const Process&) = delete;

    pid_t pid() const { return pid_; }
    void kill(int sig) const { ::kill(pid_, sig); }

    Result wait() {
        int status = 0;
        waitpid(pid_, &status, 0);
        waited_ = true;
        Result r;
        if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
        if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
        r.out = read_text(out_path_);
        r.err = read_text(err_path_);
        return r;
    }

  private:
    pid_t pid_ = -1;
    bool waited_ = false;
    std::string out_path_, err_path_;
};

// Runs a program (absolute path) to completion.
inline Result run_program(const std::vector<std::string>& argv) {
    TempDir io;
    Process p(argv, io / "stdout", io / "stderr");
    return p.wait();
}

// Runs `bedload ARGS...`.
inline Result cli(const std::vector<std::string>& args) {
    std::vector<std::string> argv;
    argv.reserve(args.size() + 1);
    argv.push_back(kBinary);
    for (const auto& a : args) argv.push_back(a);
    return run_program(argv);
}

inline std::string describe(const Result& r) {
    return "exit " + std::to_string(r.exit_code) + ", signal " + std::to_string(r.signal) +
           "\n--- stdout:\n" + r.out + "--- stderr:\n" + r.err;
}

// Waits until `path` exists, up to `timeout`.
// `bedload run` of a shipped config into dir/name, each of `sets` a --set; the file's path.
inline std::string run_config(const TempDir& dir, const std::string& scene, const std::string& name,
                              const std::vector<std::string>& sets = {}) {
    const std::string out = dir / name;
    std::vector<std::string> args = {"run", config(scene), "-o", out};
    for (const std::string& s : sets) args.insert(args.end(), {"--set", s});
    const Result r = cli(args);
    EXPECT_EQ(r.exit_code, 0) << describe(r);
    return out;
}

inline bool wait_for_file(const std::string& path, std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
        if (fs::exists(path)) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return fs::exists(path);
}

}  // namespace bedload::test
