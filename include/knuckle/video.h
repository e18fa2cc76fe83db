// Frames to files: H.264 MP4 or animated GIF through ffmpeg (Debian's package), PNG stills through
// zlib. Every file is written under a temporary name and renamed when complete.
#pragma once

#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

namespace knuckle {

class VideoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The ffmpeg to run: $KNUCKLE_FFMPEG if set, else `ffmpeg` found on PATH; "" if there is none.
std::string find_ffmpeg();

class VideoWriter {
 public:
  enum class Format { mp4, gif };
  // Starts ffmpeg reading raw RGB frames. Throws VideoError: no ffmpeg (the message suggests
  // --frames, which needs none), an output folder that cannot be written.
  VideoWriter(const std::string& path, int width, int height, double fps, Format format);
  ~VideoWriter();  // unfinished: stops ffmpeg and removes the temporary file
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  void add(const std::vector<unsigned char>& rgb);
  void finish();  // waits for ffmpeg, checks it succeeded, renames into place
  int frames() const { return frames_; }

 private:
  std::string path_, tmp_;
  int w_, h_, frames_ = 0;
  FILE* pipe_ = nullptr;
};

// An 8-bit RGB PNG (rows top-down), zlib-compressed. Throws VideoError naming the path.
void write_png(const std::string& path, const std::vector<unsigned char>& rgb, int width, int height);

// Checks a path's folder exists and is writable; throws VideoError naming it otherwise.
void check_writable(const std::string& path);

}  // namespace knuckle
