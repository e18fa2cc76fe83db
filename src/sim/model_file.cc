#include "knuckle/sim/model_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <set>
#include <vector>

#include "knuckle/io/hash.h"
#include "knuckle/io/errors.h"
#include "knuckle/io/files.h"

namespace knuckle {
namespace {

namespace fs = std::filesystem;

// Opens `path` without blocking (a FIFO's open waits for a writer otherwise) and refuses anything
// but a regular file of at most `max_bytes`. Returns the descriptor; `size` receives its size.
int open_regular(const std::string& path, const std::string& what, long long max_bytes, long long& size) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    const int e = errno;
    if (e == ENOENT || e == ENOTDIR) throw InputError(path, "", "missing: no such file; expected " + what);
    throw InputError(path, "", std::string("cannot open it (") + std::strerror(e) + "); expected " + what);
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    const bool dir = S_ISDIR(st.st_mode);
    ::close(fd);
    throw InputError(path, "", std::string(dir ? "is a folder" : "is not a regular file (a FIFO, a socket or a device)") +
                                   "; expected " + what);
  }
  if (st.st_size > max_bytes) {
    ::close(fd);
    throw InputError(path, "", "is " + std::to_string(st.st_size >> 20) + " MiB; expected " + what + " of at most " +
                                   std::to_string(max_bytes >> 20) + " MiB");
  }
  size = st.st_size;
  return fd;
}

std::string read_regular(const std::string& path, const std::string& what, long long max_bytes) {
  long long size = 0;
  const int fd = open_regular(path, what, max_bytes, size);
  std::string text(static_cast<size_t>(size), '\0');
  size_t got = 0;
  while (got < text.size()) {
    const ssize_t n = ::read(fd, text.data() + got, text.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    got += static_cast<size_t>(n);
  }
  ::close(fd);
  text.resize(got);
  return text;
}

// The first bytes of a file (for an image's or a height field's header).
std::string head_of(const std::string& path, const std::string& what, size_t n) {
  long long size = 0;
  const int fd = open_regular(path, what, std::numeric_limits<long long>::max(), size);
  std::string b(n, '\0');
  const ssize_t got = ::read(fd, b.data(), n);
  ::close(fd);
  b.resize(got > 0 ? static_cast<size_t>(got) : 0);
  return b;
}

uint32_t big_endian(const std::string& b, size_t at) {
  return static_cast<uint32_t>(static_cast<unsigned char>(b[at])) << 24 | static_cast<uint32_t>(static_cast<unsigned char>(b[at + 1])) << 16 |
         static_cast<uint32_t>(static_cast<unsigned char>(b[at + 2])) << 8 | static_cast<uint32_t>(static_cast<unsigned char>(b[at + 3]));
}
int32_t little_endian(const std::string& b, size_t at) {
  uint32_t v = 0;
  for (int k = 3; k >= 0; --k) v = v << 8 | static_cast<unsigned char>(b[at + static_cast<size_t>(k)]);
  return static_cast<int32_t>(v);
}

bool ends_with(const std::string& s, const std::string& tail) {
  if (s.size() < tail.size()) return false;
  for (size_t i = 0; i < tail.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(s[s.size() - tail.size() + i])) != tail[i]) return false;
  return true;
}

// An image file's width and height as its header gives them: a PNG's IHDR, else MuJoCo's custom
// format (int32 width, int32 height, then the pixels). False if it has no such header.
bool image_size(const std::string& path, const std::string& what, long long& w, long long& h) {
  if (ends_with(path, ".png")) {
    const std::string b = head_of(path, what, 24);
    if (b.size() < 24 || b.compare(12, 4, "IHDR") != 0) return false;
    w = big_endian(b, 16), h = big_endian(b, 20);
    return true;
  }
  const std::string b = head_of(path, what, 8);
  if (b.size() < 8) return false;
  w = little_endian(b, 0), h = little_endian(b, 4);
  return true;
}

// One start tag: its name, its attributes (entities decoded), its line.
struct Element {
  std::string name;
  std::map<std::string, std::string> attrs;
  int line = 0;
  const std::string* get(const std::string& a) const {
    auto it = attrs.find(a);
    return it == attrs.end() ? nullptr : &it->second;
  }
};

// XML's character references and the five named entities, as tinyxml2 (MuJoCo's parser) decodes them.
std::string decoded(const std::string& v) {
  std::string out;
  for (size_t i = 0; i < v.size(); ++i) {
    if (v[i] != '&') {
      out += v[i];
      continue;
    }
    const size_t semi = v.find(';', i);
    if (semi == std::string::npos) {
      out += v[i];
      continue;
    }
    const std::string ent = v.substr(i + 1, semi - i - 1);
    static const std::map<std::string, char> named = {{"amp", '&'}, {"lt", '<'}, {"gt", '>'}, {"quot", '"'}, {"apos", '\''}};
    if (auto it = named.find(ent); it != named.end()) {
      out += it->second;
    } else if (ent.size() > 1 && ent[0] == '#') {
      const bool hex = ent[1] == 'x' || ent[1] == 'X';
      const long c = std::strtol(ent.c_str() + (hex ? 2 : 1), nullptr, hex ? 16 : 10);
      if (c > 0 && c < 128) out += static_cast<char>(c);
      else out += '?';  // not a digit: the number it is in stays unreadable, as for MuJoCo
    } else {
      out += '&';
      continue;
    }
    i = semi;
  }
  return out;
}

// Every start tag of an XML text, in order. Stops at the first thing it cannot read (MuJoCo's
// parser then reports it).
std::vector<Element> elements_of(const std::string& t) {
  std::vector<Element> v;
  size_t i = 0;
  int line = 1;
  auto advance_to = [&](size_t to) {
    for (; i < to && i < t.size(); ++i)
      if (t[i] == '\n') ++line;
  };
  auto skip_past = [&](const char* end) {
    const size_t at = t.find(end, i);
    if (at == std::string::npos) return false;
    advance_to(at + std::strlen(end));
    return true;
  };
  auto is_name = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == ':' || c == '.'; };
  auto skip_space = [&] {
    while (i < t.size() && std::isspace(static_cast<unsigned char>(t[i]))) advance_to(i + 1);
  };
  while (i < t.size()) {
    const size_t lt = t.find('<', i);
    if (lt == std::string::npos) break;
    advance_to(lt);
    if (t.compare(i, 4, "<!--") == 0) {
      if (!skip_past("-->")) break;
      continue;
    }
    if (t.compare(i, 9, "<![CDATA[") == 0) {
      if (!skip_past("]]>")) break;
      continue;
    }
    if (t.compare(i, 2, "<?") == 0 || t.compare(i, 2, "<!") == 0 || t.compare(i, 2, "</") == 0) {
      if (!skip_past(">")) break;
      continue;
    }
    advance_to(i + 1);
    Element e;
    e.line = line;
    while (i < t.size() && is_name(t[i])) e.name += t[i], advance_to(i + 1);
    if (e.name.empty()) break;
    bool ok = true;
    for (;;) {
      skip_space();
      if (i >= t.size()) return v;
      if (t[i] == '>' || (t[i] == '/' && i + 1 < t.size() && t[i + 1] == '>')) {
        advance_to(i + (t[i] == '>' ? 1 : 2));
        break;
      }
      std::string name;
      while (i < t.size() && is_name(t[i])) name += t[i], advance_to(i + 1);
      skip_space();
      if (name.empty() || i >= t.size() || t[i] != '=') {
        ok = false;
        break;
      }
      advance_to(i + 1);
      skip_space();
      if (i >= t.size() || (t[i] != '"' && t[i] != '\'')) {
        ok = false;
        break;
      }
      const char q = t[i];
      const size_t end = t.find(q, i + 1);
      if (end == std::string::npos) {
        ok = false;
        break;
      }
      e.attrs[name] = decoded(t.substr(i + 1, end - i - 1));
      advance_to(end + 1);
    }
    v.push_back(std::move(e));
    if (!ok) break;
  }
  return v;
}

// The whitespace-separated numbers of an attribute (as MuJoCo reads them), as far as they read.
std::vector<double> numbers_of(const std::string& s) {
  std::vector<double> v;
  const char* p = s.c_str();
  for (;;) {
    char* end = nullptr;
    const double x = std::strtod(p, &end);
    if (end == p) break;
    v.push_back(x);
    p = end;
  }
  return v;
}

std::string count(double v) {
  char b[64];
  if (std::fabs(v) < 1e15) std::snprintf(b, sizeof b, "%.0f", v);
  else std::snprintf(b, sizeof b, "%g", v);
  return b;
}

class Scan {
 public:
  explicit Scan(std::string model) : model_(std::move(model)), dir_(fs::path(model_).parent_path()) {}

  void file(const std::string& path, int depth) {
    const std::string what = depth == 0 ? "an MJCF model file" : "an MJCF file to include";
    const std::string text = read_regular(path, what, ModelLimits::kXmlBytes);
    std::error_code ec;
    const fs::path canonical = fs::weakly_canonical(path, ec);
    if (!seen_.insert(ec ? path : canonical.string()).second) return;  // MuJoCo refuses a repeat itself
    const std::vector<Element> all = elements_of(text);
    for (const Element& e : all)  // the asset folders first: they hold wherever <compiler> stands
      if (e.name == "compiler")
        for (const char* a : {"meshdir", "texturedir", "assetdir"})
          if (const std::string* v = e.get(a)) dirs_[a] = *v;
    for (const Element& e : all) element(path, e, depth);
  }

 private:
  [[noreturn]] void fail(const std::string& file, const Element& e, const std::string& attrs, const std::string& what) const {
    throw InputError(file, "line " + std::to_string(e.line) + ", <" + e.name + " " + attrs + ">", what);
  }
  // An attribute's first number held to [lo, hi]; absent or unreadable: MuJoCo's default or error.
  void at_most(const std::string& file, const Element& e, const char* attr, double lo, long long hi, const std::string& why) const {
    const std::string* s = e.get(attr);
    if (!s) return;
    const std::vector<double> v = numbers_of(*s);
    if (v.empty()) return;
    if (!(v[0] >= lo && v[0] <= static_cast<double>(hi)))
      fail(file, e, attr, "expected at most " + count(static_cast<double>(hi)) + (lo > 0 ? " and at least " + count(lo) : "") +
                              " (" + why + "), got " + *s);
  }
  // Where MuJoCo looks for an asset's file: the model's folder, then the named asset folder.
  std::string resolve(const std::string& name, const char* folder_attr) const {
    const fs::path p(name);
    if (p.is_absolute()) return name;
    std::vector<fs::path> candidates;
    if (auto it = dirs_.find(folder_attr); it != dirs_.end()) candidates.push_back(dir_ / it->second / p);
    if (auto it = dirs_.find("assetdir"); it != dirs_.end()) candidates.push_back(dir_ / it->second / p);
    candidates.push_back(dir_ / p);
    for (const fs::path& c : candidates) {
      std::error_code ec;
      if (fs::exists(fs::symlink_status(c, ec)) || fs::exists(c, ec)) return c.string();
    }
    return "";  // none there: MuJoCo says which it could not find
  }
  // An asset file must be a regular file (MuJoCo blocks on a FIFO too).
  std::string asset(const Element& e, const char* attr, const char* folder_attr) const {
    const std::string* name = e.get(attr);
    if (!name || name->empty()) return "";
    const std::string path = resolve(*name, folder_attr);
    if (path.empty()) return "";
    long long size = 0;
    ::close(open_regular(path, std::string("the file of <") + e.name + " " + attr + "> in " + model_, std::numeric_limits<long long>::max(), size));
    return path;
  }

  void element(const std::string& file, const Element& e, int depth) {
    const std::string& n = e.name;
    if (n == "include") {
      const std::string* f = e.get("file");
      if (!f) return;
      if (depth + 1 > ModelLimits::kIncludeDepth)
        fail(file, e, "file", "includes nest deeper than " + std::to_string(ModelLimits::kIncludeDepth) + " files");
      const fs::path p(*f);
      this->file(p.is_absolute() ? *f : (dir_ / p).string(), depth + 1);
    } else if (n == "global") {
      const std::string why = "knuckle renders at most " + std::to_string(kMaxPixels) + " pixels a side";
      at_most(file, e, "offwidth", 0, ModelLimits::kOffscreenPixels, why);
      at_most(file, e, "offheight", 0, ModelLimits::kOffscreenPixels, why);
    } else if (n == "quality") {
      at_most(file, e, "shadowsize", 0, ModelLimits::kShadowSize, "a shadowsize² shadow map");
      at_most(file, e, "offsamples", 0, ModelLimits::kOffSamples, "a multisampled copy of the offscreen buffer per sample");
      for (const char* a : {"numslices", "numstacks", "numquads"})
        at_most(file, e, a, 0, ModelLimits::kShapeDivisions, "the built-in shapes' meshes");
    } else if (n == "size") {
      at_most(file, e, "njmax", -1, ModelLimits::kConstraintRows, "MuJoCo allocates an njmax × njmax matrix");
      at_most(file, e, "nconmax", -1, ModelLimits::kContacts, "contacts MuJoCo allocates");
      at_most(file, e, "nstack", -1, ModelLimits::kStackNumbers, "numbers MuJoCo allocates");
      at_most(file, e, "nuserdata", 0, ModelLimits::kStackNumbers, "numbers MuJoCo allocates");
      at_most(file, e, "nkey", 0, ModelLimits::kKeyframes, "keyframes MuJoCo allocates");
      for (const char* a : {"nuser_body", "nuser_jnt", "nuser_geom", "nuser_site", "nuser_cam", "nuser_tendon",
                            "nuser_actuator", "nuser_sensor"})
        at_most(file, e, a, -1, ModelLimits::kUserNumbers, "numbers per element MuJoCo allocates");
    } else if (n == "hfield") {
      const std::string limit = "expected at most " + count(static_cast<double>(ModelLimits::kHfieldSamples)) + " heights";
      const std::vector<double> r = e.get("nrow") ? numbers_of(*e.get("nrow")) : std::vector<double>{},
                                c = e.get("ncol") ? numbers_of(*e.get("ncol")) : std::vector<double>{};
      if (!r.empty() && !c.empty() && r[0] * c[0] > static_cast<double>(ModelLimits::kHfieldSamples))
        fail(file, e, "nrow ncol", "nrow × ncol = " + count(r[0]) + " × " + count(c[0]) + " = " + count(r[0] * c[0]) + " heights; " + limit);
      const std::string f = asset(e, "file", "meshdir");
      long long w = 0, h = 0;
      if (!f.empty() && image_size(f, "a height field file", w, h) && static_cast<double>(w) * h > ModelLimits::kHfieldSamples)
        fail(file, e, "file", f + " holds " + count(w) + " × " + count(h) + " heights; " + limit);
    } else if (n == "texture") {
      const std::string* type = e.get("type");
      const bool cube = type && (*type == "cube" || *type == "skybox");
      const std::string limit = "expected at most " + count(static_cast<double>(ModelLimits::kTexturePixels)) + " texels";
      const std::string* builtin = e.get("builtin");
      if (builtin && *builtin != "none") {
        const std::vector<double> w = e.get("width") ? numbers_of(*e.get("width")) : std::vector<double>{},
                                  h = e.get("height") ? numbers_of(*e.get("height")) : std::vector<double>{};
        const double ww = w.empty() ? 0 : w[0], hh = h.empty() ? 0 : h[0], texels = (cube ? 6 : 1) * ww * hh;
        if (texels > static_cast<double>(ModelLimits::kTexturePixels))
          fail(file, e, "width height", std::string(cube ? "6 faces × " : "") + count(ww) + " × " + count(hh) + " = " +
                                            count(texels) + " texels; " + limit);
      }
      for (const char* a : {"file", "fileright", "fileleft", "fileup", "filedown", "filefront", "fileback"}) {
        const std::string f = asset(e, a, "texturedir");
        long long w = 0, h = 0;
        if (!f.empty() && image_size(f, "a texture file", w, h) && static_cast<double>(w) * h > ModelLimits::kTexturePixels)
          fail(file, e, a, f + " is an image of " + count(w) + " × " + count(h) + " texels; " + limit);
      }
    } else if (n == "mesh" || n == "skin") {
      asset(e, "file", "meshdir");
    } else if (n == "composite") {
      const std::string* c = e.get("count");
      if (!c) return;
      double bodies = 1;
      for (double x : numbers_of(*c)) bodies *= std::max(1.0, x);
      if (bodies > static_cast<double>(ModelLimits::kCompositeBodies))
        fail(file, e, "count", "expected at most " + count(static_cast<double>(ModelLimits::kCompositeBodies)) +
                                   " bodies, got " + *c + " (" + count(bodies) + " bodies)");
    }
  }

  std::string model_;
  fs::path dir_;
  std::map<std::string, std::string> dirs_;  // <compiler meshdir texturedir assetdir>
  std::set<std::string> seen_;
};

}  // namespace

void check_model_file(const std::string& path) { Scan(path).file(path, 0); }

std::string one_line(const std::string& m) {
  std::string out;
  for (char c : m) {
    if (c == '\n' || c == '\r') {
      if (!out.empty() && out.back() != ' ') out += out.back() == ':' ? " " : "; ";
      continue;
    }
    out += c;
  }
  while (!out.empty() && (out.back() == ' ' || out.back() == ';')) out.pop_back();
  return out;
}

FingerDescription finger_description(const FingerParams& f, const PlantParams& p) {
  FingerDescription d;
  const int n = f.knuckles();
  auto list = [n](const Joints& v, double scale) {
    std::vector<double> out;
    for (int j = 0; j < n; ++j) out.push_back(v[j] * scale);
    return out;
  };
  d.link_length_mm = list(f.link_length_mm, 1);
  d.link_radius_mm = list(f.link_radius_mm, 1);
  d.range_lo_deg = list(f.range_min_rad, 180 / M_PI);
  d.range_hi_deg = list(f.range_max_rad, 180 / M_PI);
  // The shipped ranges are whole degrees: rounded back, so that rad → deg gives them exactly.
  for (std::vector<double>* r : {&d.range_lo_deg, &d.range_hi_deg})
    for (double& x : *r)
      if (std::fabs(x - std::round(x)) < 1e-9) x = std::round(x);
  d.moment_arm_mm = list(f.moment_arm_mm, 1);
  d.pressure_max_psi = f.pressure_max_psi.maxCoeff();  // the plant writes each knuckle's own
  d.tension_max_n = f.tension_max_n;
  d.fill_time_s = p.fill_time_s;
  return d;
}

std::string scenario_model_file(const FingerParams& f, const PlantParams& p, bool gripper) {
  if (p.model != "generated") return p.model_path;
  const FingerDescription d = finger_description(f, p);
  if (const std::string why = finger_description_error(d); !why.empty())
    throw InputError("the scenario's finger", "finger", "cannot be built as an MJCF model: " + why);
  const std::string text = gripper ? gripper_mjcf(d) : finger_mjcf(d);
  const uint64_t h = fnv1a_64(text);
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("knuckle-models-" + std::to_string(::getuid()));
  std::error_code ec;
  fs::create_directory(dir, ec);
  struct stat st {};
  // A folder that is this user's own and no link: another user's could hold a model of theirs.
  if (::lstat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode) || st.st_uid != ::getuid())
    throw InputError(dir.string(), "", "expected a folder of this user's for the generated MJCF models");
  ::chmod(dir.c_str(), 0700);
  char name[40];
  std::snprintf(name, sizeof name, "%s-%016llx.xml", gripper ? "gripper" : "finger", static_cast<unsigned long long>(h));
  const std::string path = (dir / name).string();
  write_file_atomic(path, text);
  return path;
}

}  // namespace knuckle
