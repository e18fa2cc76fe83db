#include "knuckle/io/files.h"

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

#include "knuckle/io/cleanup.h"
#include "knuckle/io/errors.h"

namespace knuckle {
namespace fs = std::filesystem;

namespace {

std::string errno_text() { return std::strerror(errno); }

std::string human_bytes(size_t n) {
  if (n >= (1u << 20) && n % (1u << 20) == 0) return std::to_string(n >> 20) + " MiB";
  return std::to_string(n) + " bytes";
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

// How the marker names an entry of a folder output, relative to the folder: "name" for a regular
// file, "sub/" for a folder, and "sub/name" for what is inside one. Anything else (a link, a pipe,
// a device) has no marker name: knuckle never writes one, so it is always foreign.
std::string marker_name(const fs::path& rel, const fs::file_status& st) {
  if (fs::is_regular_file(st)) return rel.generic_string();
  if (fs::is_directory(st)) return rel.generic_string() + "/";
  return "";
}

// The entries of `dir`, at any depth, that its marker does not list (all of them if it has none),
// as marker names ("x/" for a folder). A folder the marker does not list is reported whole and not
// entered; a listed name of another type (a folder where the marker lists a file) is foreign.
std::vector<std::string> foreign_entries(const fs::path& dir, bool& has_marker, std::string& kind) {
  std::set<std::string> listed;
  has_marker = false;
  struct stat mst;
  const fs::path marker_path = dir / kOutputMarker;
  std::ifstream marker;
  if (::lstat(marker_path.c_str(), &mst) == 0 && S_ISREG(mst.st_mode) && mst.st_size <= (1 << 20))
    marker.open(marker_path);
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
  fs::recursive_directory_iterator it(dir, fs::directory_options::none, ec), end;
  if (ec) throw InputError(dir.string(), "", "cannot read the folder (" + ec.message() + "); knuckle replaces only its own output folders");
  for (; it != end; it.increment(ec)) {
    if (ec) throw InputError(dir.string(), "", "cannot read the folder (" + ec.message() + "); knuckle replaces only its own output folders");
    const fs::path rel = it->path().lexically_relative(dir);
    const fs::file_status st = it->symlink_status(ec);
    std::string name = marker_name(rel, st);
    if (has_marker && name == kOutputMarker) continue;
    if (!name.empty() && listed.count(name)) continue;
    if (name.empty()) name = rel.generic_string() + " (a link or a special file)";
    foreign.push_back(name);
    if (fs::is_directory(st)) it.disable_recursion_pending();  // reported whole
  }
  std::sort(foreign.begin(), foreign.end());
  return foreign;
}

// The files read_text_file may read: regular files only, opened without blocking (a FIFO would
// wait for a writer for ever) and measured before a byte is read.
int open_regular(const std::string& path, size_t max_bytes, const std::string& what, struct stat& st) {
  // Looked at before it is opened (opening some devices does something), and again once open.
  if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode))
    throw InputError(path, "", S_ISDIR(st.st_mode) ? "is a folder; expected " + what
                                                   : "is not a regular file (a pipe, a device or a socket); expected " + what);
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw InputError(path, "", "cannot open the file (" + errno_text() + "); expected " + what);
  if (::fstat(fd, &st) != 0) {
    const std::string err = errno_text();
    ::close(fd);
    throw InputError(path, "", "cannot read the file (" + err + "); expected " + what);
  }
  std::string refusal;
  if (S_ISDIR(st.st_mode)) refusal = "is a folder; expected " + what;
  else if (!S_ISREG(st.st_mode)) refusal = "is not a regular file (a pipe, a device or a socket); expected " + what;
  else if (static_cast<unsigned long long>(st.st_size) > max_bytes)
    refusal = "is " + human_bytes(static_cast<size_t>(st.st_size)) + ", larger than " + human_bytes(max_bytes) +
              "; expected " + what + " (at most " + human_bytes(max_bytes) + ")";
  if (!refusal.empty()) {
    ::close(fd);
    throw InputError(path, "", refusal);
  }
  return fd;
}

}  // namespace

std::string strip_trailing_slashes(std::string p) {
  while (p.size() > 1 && p.back() == '/') p.pop_back();
  return p;
}


std::string read_text_file(const std::string& path, size_t max_bytes, const std::string& what) {
  struct stat st;
  const int fd = open_regular(path, max_bytes, what, st);
  // Read at most one byte more than allowed: a file that grows while it is read is refused too.
  std::string text;
  char buf[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const std::string err = errno_text();
      ::close(fd);
      throw InputError(path, "", "read failed (" + err + "); expected " + what);
    }
    if (n == 0) break;
    text.append(buf, static_cast<size_t>(n));
    if (text.size() > max_bytes) break;
  }
  ::close(fd);
  if (text.size() > max_bytes)
    throw InputError(path, "", "larger than " + human_bytes(max_bytes) + "; expected " + what + " (at most " +
                                   human_bytes(max_bytes) + ")");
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
  if (::stat(dir.c_str(), &st) != 0) throw InputError(path, "", "the folder " + dir + " does not exist");
  if (!S_ISDIR(st.st_mode)) throw InputError(path, "", dir + " is a file, not a folder; expected a path in a folder");
  if (::access(dir.c_str(), W_OK) != 0) throw InputError(path, "", "the folder " + dir + " is not writable");
}

void write_file_atomic(const std::string& path, const std::string& text) {
  check_output_file(path);
  // The name is registered before the file exists, so an interrupt in between leaves nothing.
  TemporaryGuard guard(temporary_name(path));
  const std::string& tmp = guard.path();
  const TemporaryWrite writing(path);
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
  // The folder is made inside a write: an interrupt handled between the name's registration (tmp_)
  // and the mkdir would otherwise remove nothing and leave the folder made after it.
  const TemporaryWrite making(dir_);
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
  const TemporaryWrite writing(dir_ + "/" + name);
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();  // a write the close completes can fail too
  if (!out) throw std::runtime_error(dir_ + "/" + name + ": write failed (" + errno_text() + ")");
}

void OutputFolder::commit() {
  std::ostringstream marker;
  marker << "knuckle output: " << kind_ << "\n";
  std::vector<std::string> names;
  for (const fs::directory_entry& e : fs::recursive_directory_iterator(path()))
    if (const std::string n = marker_name(e.path().lexically_relative(path()), e.symlink_status()); !n.empty())
      names.push_back(n);
  std::sort(names.begin(), names.end());
  for (const std::string& n : names) marker << n << "\n";
  write(kOutputMarker, marker.str());

  check_output_folder(dir_, kind_);  // again: something may have appeared while we worked
  rename_into_place(path(), dir_, /*replace_folder=*/true);
  tmp_.release();
}

namespace {

// What a path names: its absolute form with the links of its existing part resolved, and the
// file's identity if it exists.
struct Named {
  fs::path canonical;
  bool exists = false;
  dev_t dev = 0;
  ino_t ino = 0;
};

Named named(const std::string& path) {
  Named n;
  std::error_code ec;
  // "x/" names the folder x: without the slash, or weakly_canonical keeps an empty last part.
  n.canonical = fs::weakly_canonical(fs::absolute(strip_trailing_slashes(path)), ec);
  if (ec) n.canonical = fs::absolute(strip_trailing_slashes(path)).lexically_normal();
  n.canonical = fs::path(strip_trailing_slashes(n.canonical.string()));
  struct stat st;
  if (::stat(path.c_str(), &st) == 0) n.exists = true, n.dev = st.st_dev, n.ino = st.st_ino;
  return n;
}

bool same(const Named& a, const Named& b) {
  if (a.exists && b.exists) return a.dev == b.dev && a.ino == b.ino;
  return a.canonical == b.canonical;
}

// Whether `inner` is `outer` or lies somewhere below it.
bool within(const Named& inner, const Named& outer) {
  if (same(inner, outer)) return true;
  const fs::path rel = inner.canonical.lexically_relative(outer.canonical);
  return !rel.empty() && *rel.begin() != "..";
}

}  // namespace

IoPaths& IoPaths::input(const std::string& path, const std::string& what) {
  if (!path.empty()) uses_.push_back({path, what, false, false});
  return *this;
}
IoPaths& IoPaths::output_file(const std::string& path, const std::string& what) {
  if (!path.empty()) uses_.push_back({path, what, true, false});
  return *this;
}
IoPaths& IoPaths::output_folder(const std::string& path, const std::string& what) {
  if (!path.empty()) uses_.push_back({path, what, true, true});
  return *this;
}

void IoPaths::check() const {
  std::vector<Named> n;
  for (const Use& u : uses_) n.push_back(named(u.path));
  auto refuse = [&](size_t out, size_t other, const std::string& why) {
    const Use &o = uses_[out], &x = uses_[other];
    throw InputError(o.path, o.what,
                     why + " " + x.what + " (" + x.path + "); expected an output path that is none of the command's inputs "
                     "and no other output");
  };
  for (size_t i = 0; i < uses_.size(); ++i) {
    if (!uses_[i].output) continue;
    for (size_t j = 0; j < uses_.size(); ++j) {
      if (j == i) continue;
      const Use &o = uses_[i], &x = uses_[j];
      if (same(n[i], n[j])) {
        if (x.output && j < i) continue;  // reported once, by the first of the two
        refuse(i, j, x.output ? "is also the path of" : "would overwrite what it reads:");
      }
      if (o.folder && within(n[j], n[i]))
        refuse(i, j, x.output ? "is a folder that would hold another output," : "is a folder that holds an input,");
    }
  }
}

void write_folder_atomic(const std::string& dir, const std::vector<std::pair<std::string, std::string>>& files,
                         const std::string& kind) {
  OutputFolder out(dir, kind);
  for (const auto& [name, text] : files) out.write(name, text);
  out.commit();
}

}  // namespace knuckle
