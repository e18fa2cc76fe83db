// libFuzzer target: a command's paths, as IoPaths checks them. The input picks up to six paths
// and their roles (input, output file, output folder), each spelled from a few parts over a
// scratch tree with a file, a hard link to it, a folder, a link to the folder and names that do
// not exist yet ("./", "//", ".." included). Whenever check() accepts them, no output names the
// same file as an input or another output, and no output folder holds an input or another
// output, by an independent resolution (realpath of the deepest existing part, then inodes).
#include <limits.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "knuckle/io/errors.h"
#include "knuckle/io/files.h"

namespace fs = std::filesystem;

namespace {

// The scratch tree, made once. Each input is checked from inside it (relative paths resolve
// against it) and the working folder is restored after, as libFuzzer writes its corpus by
// relative paths.
char g_tree[] = "/tmp/knuckle-fuzz-paths-XXXXXX";
std::string g_home;

void make_tree() {
  static bool made = false;
  if (made) return;
  g_home = fs::current_path().string();
  if (!::mkdtemp(g_tree) || ::chdir(g_tree) != 0) std::abort();
  std::ofstream("file") << "x";
  fs::create_hard_link("file", "hard");
  fs::create_directory("dir");
  std::ofstream("dir/inner") << "y";
  fs::create_directory_symlink("dir", "link");
  if (::chdir(g_home.c_str()) != 0) std::abort();
  std::atexit([] {
    std::error_code ec;
    fs::remove_all(g_tree, ec);
  });
  made = true;
}

struct InTree {
  InTree() {
    if (::chdir(g_tree) != 0) std::abort();
  }
  ~InTree() {
    if (::chdir(g_home.c_str()) != 0) std::abort();
  }
};

const char* const kParts[] = {"file", "hard", "dir", "link", "inner", "new", ".", "..", "", "dir/inner"};

// An absolute path with every link in its existing part resolved; the rest appended as spelled,
// normalised. (Independent of the code under test's use of std::filesystem::weakly_canonical.)
std::string resolve(const std::string& p) {
  std::string abs = p.empty() || p[0] != '/' ? fs::current_path().string() + "/" + p : p;
  std::string head = abs, tail;
  char buf[PATH_MAX];
  while (!head.empty()) {
    if (::realpath(head.c_str(), buf)) return fs::path(std::string(buf) + "/" + tail).lexically_normal().string();
    const size_t slash = head.find_last_of('/');
    if (slash == std::string::npos) break;
    tail = head.substr(slash + 1) + (tail.empty() ? "" : "/" + tail);
    head = head.substr(0, slash);
  }
  return fs::path(abs).lexically_normal().string();
}

std::string without_trailing_slash(std::string p) {
  while (p.size() > 1 && p.back() == '/') p.pop_back();
  return p;
}

bool same_file(const std::string& a, const std::string& b) {
  struct stat sa, sb;
  if (::stat(a.c_str(), &sa) == 0 && ::stat(b.c_str(), &sb) == 0) return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
  return without_trailing_slash(resolve(a)) == without_trailing_slash(resolve(b));
}

bool inside(const std::string& inner, const std::string& outer) {
  if (same_file(inner, outer)) return true;
  const std::string ri = without_trailing_slash(resolve(inner)), ro = without_trailing_slash(resolve(outer));
  return ri.size() > ro.size() && ri.compare(0, ro.size(), ro) == 0 && (ro == "/" || ri[ro.size()] == '/');
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  make_tree();
  const InTree in_tree;
  struct Use {
    std::string path;
    int role;  // 0 input, 1 output file, 2 output folder
  };
  std::vector<Use> uses;
  size_t i = 0;
  while (i < size && uses.size() < 6) {
    const uint8_t head = data[i++];
    Use u;
    u.role = head % 3;
    const int parts = 1 + (head / 3) % 3;
    if (head & 0x80) u.path = "./";
    if (head & 0x40) u.path = fs::current_path().string() + "//";  // absolute, with a doubled slash
    for (int k = 0; k < parts && i < size; ++k) u.path += std::string(k ? "/" : "") + kParts[data[i++] % 10];
    if (u.path.empty()) continue;
    uses.push_back(u);
  }
  knuckle::IoPaths io;
  for (const Use& u : uses) {
    if (u.role == 0) io.input(u.path, "an input");
    else if (u.role == 1) io.output_file(u.path, "an output file");
    else io.output_folder(u.path, "an output folder");
  }
  try {
    io.check();
  } catch (const knuckle::InputError&) {
    return 0;
  }
  for (size_t a = 0; a < uses.size(); ++a) {
    if (uses[a].role == 0) continue;
    for (size_t b = 0; b < uses.size(); ++b) {
      if (a == b) continue;
      if (same_file(uses[a].path, uses[b].path)) __builtin_trap();  // an output that is an input or another output
      if (uses[a].role == 2 && inside(uses[b].path, uses[a].path)) __builtin_trap();  // held by an output folder
    }
  }
  return 0;
}
