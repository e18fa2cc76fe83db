// Reading the user's files with limits, and writing outputs so that nobody's data is lost.
//
// The promises (README "Inputs and outputs: what knuckle promises"):
// - Every output appears whole or not at all: it is written under a temporary name beside its
//   final place and renamed when complete; an error or an interrupt removes the temporary.
// - A file output replaces only a regular file. A directory, a device or a symbolic link at the
//   path is refused (InputError), and nothing is touched.
// - A folder output (a run folder, a sweep's folder, a folder of frames) replaces only a folder
//   that knuckle wrote itself and that holds nothing else: knuckle leaves a marker file,
//   `.knuckle-output`, listing every file and folder it wrote at any depth. An empty folder may be
//   used too. Anything else, however deep, is refused (InputError) and nothing is deleted.
// - No output is one of the command's inputs, or another of its outputs, or inside one of its
//   output folders, and no output folder holds an input (IoPaths, checked before the work).
// - Inputs are read only from regular files, measured before they are read: a pipe, a device or
//   a file over the limit is refused at once.
#pragma once

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "knuckle/io/cleanup.h"

namespace knuckle {

// Limits on what knuckle reads (a bigger file is refused with InputError, not read whole).
constexpr size_t kMaxScenarioBytes = 1 << 20;      // a scenario is a few kB
constexpr size_t kMaxTableBytes = 256u << 20;      // trace.csv, trials.csv

// Reads a whole regular file of at most `max_bytes`; `what` describes it for the messages ("a
// scenario YAML file"). Throws InputError naming the path: missing, a folder, a pipe or a device,
// unreadable, too large (refused from its size before reading).
std::string read_text_file(const std::string& path, size_t max_bytes, const std::string& what);

// Refuses (InputError) a file output path that must not be written: empty, ending in '/', an
// existing folder or anything else that is not a regular file, or in a folder that does not
// exist or is not writable. Commands call it before the work, so a bad path costs nothing.
// "out/run//" → "out/run" (a lone "/" stays).
std::string strip_trailing_slashes(std::string p);

void check_output_file(const std::string& path);

// Writes `text` to `path` atomically (temporary file in the same folder, then rename).
// Throws InputError for a path check_output_file refuses, std::runtime_error when writing fails.
void write_file_atomic(const std::string& path, const std::string& text);

// The marker a folder output carries: its first line names knuckle, the rest the files it wrote.
constexpr const char* kOutputMarker = ".knuckle-output";

// Refuses (InputError) a folder output that may not be replaced (see the top of this file), or
// whose parent folder does not exist. Trailing slashes are ignored; ".", ".." and "/" are refused,
// as are the current folder and the folders above it. With `kind`, an output of another kind
// (a run folder where frames should go) is refused too.
void check_output_folder(const std::string& dir, const std::string& kind = "");

// A folder output being built: files go into path() (a sibling temporary folder); commit()
// writes the marker and renames it into place, replacing a previous output of knuckle's.
// Destroyed uncommitted, it removes the temporary folder. The target is checked on construction.
class OutputFolder {
 public:
  // `kind` says what wrote it (e.g. "run folder of knuckle episode"), for the marker.
  OutputFolder(std::string dir, std::string kind);
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  const std::string& path() const { return tmp_.path(); }  // write here
  const std::string& target() const { return dir_; }
  void write(const std::string& name, const std::string& text);  // one file into path()
  void commit();

 private:
  std::string dir_, kind_;
  TemporaryGuard tmp_;  // registered before the folder exists; removed unless committed
};

// The paths one command reads and writes, checked together before the work. check() refuses
// (InputError naming both paths and what each is for): an output that is one of the inputs or
// another output, an output inside an output folder, and an output folder that is an input or
// holds one. Paths are compared by what they name, not how they are spelled: links resolved,
// "./x" equal to "x", a hard link equal to its file. An output inside an input folder is allowed
// (a still beside the run folder's trace), unless it is one of that folder's input files.
class IoPaths {
 public:
  // `what` says what the path is for, for the messages: "--summary-json", "the scenario".
  IoPaths& input(const std::string& path, const std::string& what);
  IoPaths& output_file(const std::string& path, const std::string& what);
  IoPaths& output_folder(const std::string& path, const std::string& what);
  void check() const;

 private:
  struct Use {
    std::string path, what;
    bool output, folder;
  };
  std::vector<Use> uses_;
};

// Writes a folder of files (name → text) as a whole, with the rules of OutputFolder.
void write_folder_atomic(const std::string& dir, const std::vector<std::pair<std::string, std::string>>& files,
                         const std::string& kind);

}  // namespace knuckle
