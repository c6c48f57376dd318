// Movies: raw RGB frames piped to the ffmpeg command-line tool (H.264 MP4, or GIF).
#pragma once
#include <sys/types.h>

#include <memory>
#include <string>

#include "render/image.hpp"

namespace bedload::render {

// The ffmpeg executable on PATH; throws InputError naming the Debian package when missing.
std::string find_ffmpeg();

enum class VideoFormat { mp4, gif };

class VideoEncoder {
  public:
    // Starts ffmpeg writing `path` + ".part"; finish() renames it to `path`.
    VideoEncoder(VideoFormat format, const std::string& path, int width, int height, double fps);
    ~VideoEncoder();  // a movie not finished is discarded
    VideoEncoder(const VideoEncoder&) = delete;
    VideoEncoder& operator=(const VideoEncoder&) = delete;

    void write(const Image& frame);
    void finish();
    std::size_t frames() const { return frames_; }

  private:
    VideoFormat format_;
    int width_, height_;
    PendingFile out_;
    std::string log_;
    pid_t pid_ = -1;
    int pipe_ = -1;
    std::size_t frames_ = 0;
    [[noreturn]] void fail(const std::string& what);
    int wait();
};

}  // namespace bedload::render
