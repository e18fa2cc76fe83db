// libFuzzer target: the marker of a folder output against the tree it describes. The input is a
// marker's text, a NUL, then one entry a line: "f NAME" a file, "d NAME" a folder, "l NAME" a
// link, NAME a relative path over a few letters. The tree is built in a scratch folder and
// check_output_folder asked whether knuckle may replace it. Whenever it says yes, every entry of
// the tree, at any depth, must be one the marker lists with its type (a file as "x", a folder as
// "x/"): a tree with anything else would lose a user's file.
#include <sys/stat.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "knuckle/io/errors.h"
#include "knuckle/io/files.h"

namespace fs = std::filesystem;

namespace {

// A scratch folder, made once and removed at exit.
const fs::path& scratch() {
  static char t[] = "/tmp/knuckle-fuzz-marker-XXXXXX";
  static const fs::path p = [] {
    if (!::mkdtemp(t)) std::abort();
    std::atexit([] {
      std::error_code ec;
      fs::remove_all(t, ec);
    });
    return fs::path(t);
  }();
  return p;
}

// A relative path of at most three parts over [a-c], or "" if the line's name is not one.
std::string clean(const std::string& name) {
  std::string out, part;
  int parts = 0;
  std::stringstream ss(name);
  while (std::getline(ss, part, '/')) {
    if (part.empty() || part.size() > 3 || ++parts > 3) return "";
    for (char c : part)
      if (c < 'a' || c > 'c') return "";
    out += (out.empty() ? "" : "/") + part;
  }
  return out;
}

// What the marker lists, read as files.h documents it (an independent reading of the format).
std::set<std::string> listed(const std::string& marker, bool& valid) {
  std::set<std::string> names;
  std::istringstream in(marker);
  std::string line;
  valid = std::getline(in, line) && line.rfind("knuckle output: ", 0) == 0;
  while (std::getline(in, line))
    if (!line.empty()) names.insert(line);
  return names;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  const size_t nul = input.find('\0');
  if (nul == std::string::npos || nul > 2048) return 0;
  const std::string marker = input.substr(0, nul);
  const fs::path dir = scratch() / "out";
  std::error_code ec;
  fs::remove_all(dir, ec);
  fs::create_directory(dir);
  std::ofstream(dir / knuckle::kOutputMarker, std::ios::binary) << marker;
  std::istringstream entries(input.substr(nul + 1));
  std::string line;
  for (int n = 0; std::getline(entries, line) && n < 16; ++n) {
    if (line.size() < 3 || line[1] != ' ') continue;
    const std::string name = clean(line.substr(2));
    if (name.empty()) continue;
    const fs::path p = dir / name;
    fs::create_directories(p.parent_path(), ec);
    if (ec || fs::exists(fs::symlink_status(p))) continue;
    if (line[0] == 'f') std::ofstream(p) << "x";
    else if (line[0] == 'd') fs::create_directory(p, ec);
    else if (line[0] == 'l') fs::create_symlink("/tmp", p, ec);
  }
  bool replaceable = true;
  try {
    knuckle::check_output_folder(dir.string());
  } catch (const knuckle::InputError&) {
    replaceable = false;
  }
  if (!replaceable) return 0;
  bool valid = false;
  const std::set<std::string> names = listed(marker, valid);
  for (auto it = fs::recursive_directory_iterator(dir); it != fs::recursive_directory_iterator(); ++it) {
    const std::string rel = it->path().lexically_relative(dir).generic_string();
    if (valid && rel == knuckle::kOutputMarker) continue;
    const fs::file_status st = it->symlink_status();
    const bool ok = valid && ((fs::is_regular_file(st) && names.count(rel)) || (fs::is_directory(st) && names.count(rel + "/")));
    if (!ok) __builtin_trap();  // knuckle would have replaced (deleted) a file it did not write
  }
  return 0;
}
