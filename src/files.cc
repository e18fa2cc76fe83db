#include "knuckle/files.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "knuckle/cleanup.h"
#include "knuckle/errors.h"

namespace knuckle {
namespace fs = std::filesystem;

namespace {

std::string errno_text() { return std::strerror(errno); }

std::string human_bytes(size_t n) {
  if (n >= (1u << 20) && n % (1u << 20) == 0) return std::to_string(n >> 20) + " MiB";
  return std::to_string(n) + " bytes";
}

std::string strip_trailing_slashes(std::string p) {
  while (p.size() > 1 && p.back() == '/') p.pop_back();
  return p;
}

std::string parent_of(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
}

std::string list_some(const std::vector<std::string>& names) {
  std::string s;
  for (size_t i = 0; i < names.size() && i < 3; ++i) s += (i ? ", " : "") + names[i];
  if (names.size() > 3) s += " and " + std::to_string(names.size() - 3) + " more";
  return s;
}

// The entries of `dir` (top level) that its marker does not list; all of them if it has none.
std::vector<std::string> foreign_entries(const fs::path& dir, bool& has_marker, std::string& kind) {
  std::set<std::string> listed;
  has_marker = false;
  std::ifstream marker(dir / kOutputMarker);
  if (marker) {
    std::string line;
    std::getline(marker, line);
    const std::string prefix = "knuckle output: ";
    if (line.rfind(prefix, 0) == 0) {
      has_marker = true;
      kind = line.substr(prefix.size());
      while (std::getline(marker, line))
        if (!line.empty()) listed.insert(line);
    }
  }
  std::vector<std::string> foreign;
  std::error_code ec;
  fs::directory_iterator it(dir, ec);
  if (ec) throw InputError(dir.string(), "", "cannot read the folder (" + ec.message() + "); knuckle replaces only its own output folders");
  for (const fs::directory_entry& e : it) {
    std::string name = e.path().filename().string();
    if ((has_marker && name == kOutputMarker) || listed.count(name)) continue;
    if (e.is_directory() && !e.is_symlink()) name += "/";
    foreign.push_back(name);
  }
  std::sort(foreign.begin(), foreign.end());
  return foreign;
}

}  // namespace

std::string read_text_file(const std::string& path, size_t max_bytes, const std::string& what) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0)
    throw InputError(path, "", "cannot open the file (" + errno_text() + "); expected " + what);
  if (S_ISDIR(st.st_mode)) throw InputError(path, "", "is a folder; expected " + what);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot open the file (" + errno_text() + "); expected " + what);
  // Read at most one byte more than allowed: a device like /dev/zero has no size to check first.
  std::string text;
  char buf[1 << 16];
  while (in && text.size() <= max_bytes) {
    in.read(buf, sizeof buf);
    text.append(buf, static_cast<size_t>(in.gcount()));
  }
  if (text.size() > max_bytes)
    throw InputError(path, "", "larger than " + human_bytes(max_bytes) + "; expected " + what + " (at most " +
                                   human_bytes(max_bytes) + ")");
  if (in.bad()) throw InputError(path, "", "read failed (" + errno_text() + "); expected " + what);
  return text;
}

void check_output_file(const std::string& path) {
  if (path.empty()) throw InputError("command line", "", "an output path is empty; expected a file name");
  if (path.back() == '/') throw InputError(path, "", "ends in '/'; expected the name of a file to write, not a folder");
  struct stat st;
  if (::lstat(path.c_str(), &st) == 0) {
    if (S_ISDIR(st.st_mode))
      throw InputError(path, "", "is a folder; knuckle writes a file here and will not replace a folder");
    if (!S_ISREG(st.st_mode))
      throw InputError(path, "",
                       "is not a regular file (a link, a device or a pipe); knuckle replaces only regular files");
  }
  const std::string dir = parent_of(path);
  if (::stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
    throw InputError(path, "", "the folder " + dir + " does not exist");
  if (::access(dir.c_str(), W_OK) != 0) throw InputError(path, "", "the folder " + dir + " is not writable");
}

void write_file_atomic(const std::string& path, const std::string& text) {
  check_output_file(path);
  // The name is registered before the file exists, so an interrupt in between leaves nothing.
  TemporaryGuard guard(temporary_name(path));
  const std::string& tmp = guard.path();
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) throw std::runtime_error(path + ": cannot write (" + errno_text() + ")");
  for (size_t done = 0; done < text.size();) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const std::string err = errno_text();
      ::close(fd);
      throw std::runtime_error(path + ": write failed (" + err + ")");
    }
    done += static_cast<size_t>(n);
  }
  if (::close(fd) != 0) throw std::runtime_error(path + ": write failed (" + errno_text() + ")");
  rename_into_place(tmp, path);
  guard.release();
}

void check_output_folder(const std::string& dir_in, const std::string& kind) {
  if (dir_in.empty()) throw InputError("command line", "", "an output folder is empty; expected a folder name");
  const std::string dir = strip_trailing_slashes(dir_in);
  const std::string last = fs::path(dir).filename().string();
  if (dir == "/" || last == "." || last == "..")
    throw InputError(dir_in, "", "names the current folder, one above it or the root; expected a new folder's name, e.g. out/run");
  std::error_code ec;
  const fs::path here = fs::current_path(ec), target = fs::weakly_canonical(fs::absolute(dir), ec);
  if (!here.empty() && !target.empty()) {
    const fs::path rel = here.lexically_relative(target);
    if (!rel.empty() && *rel.begin() != "..")
      throw InputError(dir_in, "", "is the current folder or one above it; expected a new folder's name, e.g. out/run");
  }
  struct stat st;
  if (::lstat(dir.c_str(), &st) != 0) {
    // A new folder: its parents are made as needed, from the nearest one that exists, which must
    // be a writable folder (checked now, not after the work).
    fs::path up = fs::path(dir).parent_path();
    while (!up.empty() && ::lstat(up.c_str(), &st) != 0) up = up.parent_path();
    const std::string base = up.empty() ? "." : up.string();
    if (::stat(base.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
      throw InputError(dir_in, "", base + " is not a folder; expected a path whose parent folders exist or can be made");
    if (::access(base.c_str(), W_OK) != 0) throw InputError(dir_in, "", "the folder " + base + " is not writable");
    return;
  }
  if (S_ISLNK(st.st_mode)) throw InputError(dir_in, "", "is a symbolic link; knuckle writes a folder here and will not replace a link");
  if (!S_ISDIR(st.st_mode)) throw InputError(dir_in, "", "is a file; knuckle writes a folder here and will not replace a file");
  bool marked = false;
  std::string found_kind;
  const std::vector<std::string> foreign = foreign_entries(dir, marked, found_kind);
  if (marked && !kind.empty() && found_kind != kind)
    throw InputError(dir_in, "", "is a " + found_kind + ", not a " + kind +
                                     "; knuckle replaces an output only with one of its own kind. Choose a new folder");
  if (foreign.empty()) return;
  throw InputError(dir_in, "",
                   std::string(marked ? "holds files that knuckle did not write" : "is a folder that knuckle did not write") +
                       " (" + list_some(foreign) +
                       "); knuckle replaces only its own output folders, and deletes nothing else. Choose a new "
                       "folder, or move those files away");
}

OutputFolder::OutputFolder(std::string dir, std::string kind)
    : dir_(strip_trailing_slashes(dir)), kind_(std::move(kind)), tmp_(temporary_name(dir_)) {
  check_output_folder(dir, kind_);
  const std::string parent = parent_of(dir_);
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) throw std::runtime_error(dir_ + ": cannot make the folder " + parent + " (" + ec.message() + ")");
  if (::mkdir(path().c_str(), 0777) != 0)
    throw std::runtime_error(dir_ + ": cannot make a temporary folder beside it (" + errno_text() + ")");
}

OutputFolder::~OutputFolder() = default;  // the guard removes an uncommitted folder

void OutputFolder::write(const std::string& name, const std::string& text) {
  const std::string p = path() + "/" + name;
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << text;
  out.flush();
  if (!out) throw std::runtime_error(dir_ + "/" + name + ": write failed (" + errno_text() + ")");
}

void OutputFolder::commit() {
  std::ostringstream marker;
  marker << "knuckle output: " << kind_ << "\n";
  std::vector<std::string> names;
  for (const fs::directory_entry& e : fs::directory_iterator(path())) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  for (const std::string& n : names) marker << n << "\n";
  write(kOutputMarker, marker.str());

  check_output_folder(dir_, kind_);  // again: something may have appeared while we worked
  rename_into_place(path(), dir_, /*replace_folder=*/true);
  tmp_.release();
}

void write_folder_atomic(const std::string& dir, const std::vector<std::pair<std::string, std::string>>& files,
                         const std::string& kind) {
  OutputFolder out(dir, kind);
  for (const auto& [name, text] : files) out.write(name, text);
  out.commit();
}

}  // namespace knuckle
