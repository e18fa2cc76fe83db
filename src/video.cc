#include "knuckle/video.h"

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <zlib.h>

#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <sstream>

#include "knuckle/trace.h"

namespace knuckle {
namespace {

std::string folder_of(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
}

std::string shell_quote(const std::string& s) {
  std::string o = "'";
  for (char c : s) o += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return o + "'";
}

}  // namespace

void check_writable(const std::string& path) {
  const std::string dir = folder_of(path);
  struct stat st;
  if (::stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
    throw VideoError(path + ": the folder " + dir + " does not exist");
  if (::access(dir.c_str(), W_OK) != 0) throw VideoError(path + ": the folder " + dir + " is not writable");
}

std::string find_ffmpeg() {
  if (const char* e = std::getenv("KNUCKLE_FFMPEG")) return ::access(e, X_OK) == 0 ? e : "";
  const char* path = std::getenv("PATH");
  std::stringstream ss(path ? path : "/usr/bin:/bin");
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    const std::string f = (dir.empty() ? "." : dir) + "/ffmpeg";
    if (::access(f.c_str(), X_OK) == 0) return f;
  }
  return "";
}

VideoWriter::VideoWriter(const std::string& path, int width, int height, double fps, Format format)
    : path_(path), w_(width), h_(height) {
  const std::string ffmpeg = find_ffmpeg();
  if (ffmpeg.empty())
    throw VideoError(path + ": ffmpeg was not found (install Debian's ffmpeg package, or write PNG stills with "
                            "--frames DIR, which needs no ffmpeg)");
  check_writable(path);
  tmp_ = path + ".tmp." + std::to_string(::getpid());
  char size[64], rate[32];
  std::snprintf(size, sizeof size, "%dx%d", width, height);
  std::snprintf(rate, sizeof rate, "%.6g", fps);
  std::string cmd = shell_quote(ffmpeg) + " -hide_banner -loglevel error -y -f rawvideo -pix_fmt rgb24 -s " + size +
                    " -r " + rate + " -i - ";
  if (format == Format::mp4) {
    // yuv420p so that ordinary players open it; H.264 needs even sizes.
    cmd += "-vf 'pad=ceil(iw/2)*2:ceil(ih/2)*2' -c:v libx264 -preset veryfast -crf 20 -pix_fmt yuv420p "
           "-movflags +faststart -f mp4 ";
  } else {
    cmd += "-vf 'split[a][b];[a]palettegen=stats_mode=diff[p];[b][p]paletteuse' -f gif ";
  }
  cmd += shell_quote(tmp_);
  pipe_ = ::popen(cmd.c_str(), "w");
  if (!pipe_) throw VideoError(path + ": cannot start ffmpeg (" + std::strerror(errno) + ")");
}

void VideoWriter::add(const std::vector<unsigned char>& rgb) {
  if (!pipe_) throw VideoError(path_ + ": the video is already finished");
  if (rgb.size() != static_cast<size_t>(w_) * h_ * 3) throw VideoError(path_ + ": frame of the wrong size");
  if (std::fwrite(rgb.data(), 1, rgb.size(), pipe_) != rgb.size())
    throw VideoError(path_ + ": ffmpeg stopped taking frames");
  ++frames_;
}

void VideoWriter::finish() {
  if (!pipe_) return;
  const int st = ::pclose(pipe_);
  pipe_ = nullptr;
  if (!WIFEXITED(st) || WEXITSTATUS(st) != 0) {
    std::remove(tmp_.c_str());
    throw VideoError(path_ + ": ffmpeg failed (exit status " + std::to_string(WEXITSTATUS(st)) + ")");
  }
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0) {
    std::remove(tmp_.c_str());
    throw VideoError(path_ + ": cannot rename the finished video into place");
  }
}

VideoWriter::~VideoWriter() {
  if (pipe_) {
    ::pclose(pipe_);  // ffmpeg sees end of input; whatever it wrote is discarded
    std::remove(tmp_.c_str());
  }
}

void write_png(const std::string& path, const std::vector<unsigned char>& rgb, int width, int height) {
  check_writable(path);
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
  try {
    write_file_atomic(path, out);
  } catch (const std::exception& e) {
    throw VideoError(e.what());
  }
}

}  // namespace knuckle
