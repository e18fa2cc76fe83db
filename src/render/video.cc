#include "knuckle/render/video.h"

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <zlib.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <sstream>

#include "knuckle/io/files.h"

namespace knuckle {
std::string find_ffmpeg() {
  if (const char* e = std::getenv("KNUCKLE_FFMPEG")) return ::access(e, X_OK) == 0 ? e : "";
  return find_program("ffmpeg");
}

VideoWriter::VideoWriter(const std::string& path, int width, int height, double fps, Format format)
    : path_(path), w_(width), h_(height) {
  const std::string ffmpeg = find_ffmpeg();
  if (ffmpeg.empty())
    throw VideoError(path + ": ffmpeg was not found (install Debian's ffmpeg package, or write PNG stills with "
                            "--frames DIR, which needs no ffmpeg)");
  check_output_file(path);
  // ffmpeg creates the temporary itself; registered first, so an interrupt removes it.
  tmp_ = std::make_unique<TemporaryGuard>(temporary_name(path));
  char size[64], rate[32];
  std::snprintf(size, sizeof size, "%dx%d", width, height);
  std::snprintf(rate, sizeof rate, "%.6g", fps);
  std::vector<std::string> argv = {ffmpeg, "-nostdin", "-hide_banner", "-loglevel", "error", "-y", "-f", "rawvideo",
                                   "-pix_fmt", "rgb24", "-s", size, "-r", rate, "-i", "pipe:0"};
  if (format == Format::mp4) {
    // yuv420p so that ordinary players open it; H.264 needs even sizes.
    argv.insert(argv.end(), {"-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-c:v", "libx264", "-preset", "veryfast", "-crf",
                             "20", "-pix_fmt", "yuv420p", "-movflags", "+faststart", "-f", "mp4"});
  } else {
    argv.insert(argv.end(), {"-vf", "split[a][b];[a]palettegen=stats_mode=diff[p];[b][p]paletteuse", "-f", "gif"});
  }
  // ffmpeg reads an output name as an option if it starts with '-' and as a protocol if it has a
  // ':' ("pipe:1.mp4" is stdout); with "file:" before it, its file protocol takes the rest as a
  // plain path, whatever it holds.
  argv.push_back("file:" + tmp_->path());
  try {
    ffmpeg_ = std::make_unique<ChildProcess>(argv, true);
  } catch (const std::exception& e) {
    throw VideoError(path + ": cannot start ffmpeg (" + e.what() + ")");
  }
}

void VideoWriter::fail(const std::string& what) {
  const ChildStatus st = ffmpeg_->wait();
  ffmpeg_.reset();
  tmp_.reset();  // removes whatever ffmpeg wrote
  throw std::runtime_error(path_ + ": " + what + " (ffmpeg " + st.describe() + ")");
}

void VideoWriter::add(const std::vector<unsigned char>& rgb) {
  if (!ffmpeg_) throw std::logic_error(path_ + ": the video is already finished");
  if (rgb.size() != static_cast<size_t>(w_) * h_ * 3) throw std::logic_error(path_ + ": frame of the wrong size");
  if (!ffmpeg_->write(rgb.data(), rgb.size())) fail("ffmpeg stopped taking frames after " + std::to_string(frames_));
  ++frames_;
}

void VideoWriter::finish() {
  if (!ffmpeg_) return;
  const ChildStatus st = ffmpeg_->wait();
  ffmpeg_.reset();
  if (!st.ok()) {
    tmp_.reset();
    throw std::runtime_error(path_ + ": ffmpeg failed (" + st.describe() + ")");
  }
  rename_into_place(tmp_->path(), path_);  // throws (and the guard removes it) if that fails
  tmp_->release();
  tmp_.reset();
}

VideoWriter::~VideoWriter() = default;  // ffmpeg stopped (ChildProcess), then the temporary removed

void write_png(const std::string& path, const std::vector<unsigned char>& rgb, int width, int height) {
  check_output_file(path);
  // Each row is prefixed with filter type 0 (none), then the whole is deflated.
  std::vector<unsigned char> raw;
  raw.reserve(static_cast<size_t>(height) * (width * 3 + 1));
  for (int y = 0; y < height; ++y) {
    raw.push_back(0);
    raw.insert(raw.end(), rgb.begin() + static_cast<long>(y) * width * 3, rgb.begin() + static_cast<long>(y + 1) * width * 3);
  }
  uLongf zlen = compressBound(raw.size());
  std::vector<unsigned char> z(zlen);
  if (compress2(z.data(), &zlen, raw.data(), raw.size(), 6) != Z_OK) throw VideoError(path + ": PNG compression failed");
  z.resize(zlen);
  std::string out("\x89PNG\r\n\x1a\n", 8);
  auto be32 = [](std::string& s, uint32_t v) {
    for (int k = 3; k >= 0; --k) s += static_cast<char>((v >> (8 * k)) & 0xff);
  };
  auto chunk = [&](const char* type, const unsigned char* data, size_t n) {
    be32(out, static_cast<uint32_t>(n));
    std::string body(type, 4);
    body.append(reinterpret_cast<const char*>(data), n);
    out += body;
    be32(out, static_cast<uint32_t>(crc32(0, reinterpret_cast<const Bytef*>(body.data()), body.size())));
  };
  unsigned char ihdr[13];
  for (int k = 0; k < 4; ++k) ihdr[k] = (width >> (24 - 8 * k)) & 0xff, ihdr[4 + k] = (height >> (24 - 8 * k)) & 0xff;
  ihdr[8] = 8, ihdr[9] = 2, ihdr[10] = 0, ihdr[11] = 0, ihdr[12] = 0;  // 8-bit RGB
  chunk("IHDR", ihdr, 13);
  chunk("IDAT", z.data(), z.size());
  chunk("IEND", nullptr, 0);
  write_file_atomic(path, out);
}

}  // namespace knuckle
