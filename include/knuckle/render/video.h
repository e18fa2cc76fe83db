// Frames to files: H.264 MP4 or animated GIF through ffmpeg (Debian's package), PNG stills through
// zlib. Every file is written under a temporary name and renamed when complete.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "knuckle/io/child_process.h"
#include "knuckle/io/cleanup.h"
#include "knuckle/io/errors.h"

namespace knuckle {

// A video that cannot be started as asked (no ffmpeg, an output path that is refused): bad input,
// exit 2. ffmpeg failing while it encodes is a run-time failure (std::runtime_error, exit 1).
class VideoError : public InputError {
 public:
  using InputError::InputError;
};

// The ffmpeg to run: $KNUCKLE_FFMPEG if set, else `ffmpeg` found on PATH; "" if there is none.
std::string find_ffmpeg();

class VideoWriter {
 public:
  enum class Format { mp4, gif };
  // Starts ffmpeg (an argument vector, no shell) reading raw RGB frames. Throws VideoError: no
  // ffmpeg (the message suggests --frames, which needs none), an output path that is refused.
  VideoWriter(const std::string& path, int width, int height, double fps, Format format);
  ~VideoWriter();  // unfinished: stops ffmpeg and removes the temporary file
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  // Throws std::runtime_error with ffmpeg's own message and status if it stopped taking frames.
  void add(const std::vector<unsigned char>& rgb);
  void finish();  // waits for ffmpeg, checks it succeeded, renames into place
  int frames() const { return frames_; }

 private:
  [[noreturn]] void fail(const std::string& what);
  std::string path_;
  int w_, h_, frames_ = 0;
  std::unique_ptr<TemporaryGuard> tmp_;
  std::unique_ptr<ChildProcess> ffmpeg_;
};

// An 8-bit RGB PNG (rows top-down), zlib-compressed. Throws VideoError naming the path.
void write_png(const std::string& path, const std::vector<unsigned char>& rgb, int width, int height);


}  // namespace knuckle
