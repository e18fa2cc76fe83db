// What can go wrong, as the user sees it: one base for bad input, one table of exit codes.
//
// Bad input is anything the user can fix by changing what they gave knuckle: a scenario file, a
// flag, a run folder, a trace, an MJCF model, an output path that must not be overwritten. It
// names the file (or "command line"), where in it (a key, a line and column, a flag) and what was
// expected, and the CLI exits with kExitBadInput. Anything else that stops a command (a full disk,
// a child program that died) is a run-time failure, kExitFailure.
#pragma once

#include <stdexcept>
#include <string>

namespace knuckle {

// The CLI's exit codes, in one place (README "Inputs and outputs").
enum ExitCode : int {
  kExitOk = 0,           // the goal was reached, or the command did what it was asked
  kExitFailure = 1,      // a run-time failure: cannot write, a child program failed, out of memory
  kExitBadInput = 2,     // InputError: the message names the file, where and what was expected
  kExitUnreachable = 3,  // the goal cannot be reached; the summary says why
  kExitCutOff = 4,       // the step cap or the overall cut-off stopped the run
  // Killed by a signal: 128 + the signal, as a shell reports it; temporaries are removed first.
  kExitSigInt = 130,
  kExitSigTerm = 143,
};

class InputError : public std::runtime_error {
 public:
  // `where` may be empty (the whole file); e.g. "key 'finger.sigma'", "line 3, column 'p1_psi'".
  InputError(const std::string& file, const std::string& where, const std::string& what);
  // A message that already says everything (file and expectation included).
  explicit InputError(const std::string& message);
  const std::string& file() const { return file_; }
  const std::string& where() const { return where_; }
  const std::string& detail() const { return detail_; }  // what was expected, without file/where

 private:
  std::string file_, where_, detail_;
};

}  // namespace knuckle
