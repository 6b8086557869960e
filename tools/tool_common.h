// Helpers shared by the command-line tools: error reporting with exit codes, a progress bar
// on stderr (only when stderr is a terminal), and CLI11 parsing that maps usage errors to
// exit code 1.
#pragma once

#include <CLI/CLI.hpp>

#include <cstdint>
#include <functional>
#include <string>

#include "base/status.h"

namespace mc::tools {

// Prints "<tool>: error: <code>: <message>" on stderr and returns the documented exit code.
int report_failure(const char* tool, const Status& status);

// Parses argv; returns -1 to go on, or the exit code to return (0 for --help, 1 for usage).
int parse_command_line(CLI::App& app, int argc, char** argv);

// The whole of a tool's main(): parses argv, runs `run`, reports a failure; returns the exit
// code.
int run_tool(const char* tool, CLI::App& app, int argc, char** argv,
             const std::function<Status()>& run);

class Progress {
 public:
  Progress(const char* label, uint64_t total);
  ~Progress();
  void update(uint64_t done);

 private:
  const char* label_;
  uint64_t total_;
  bool enabled_;
};

}  // namespace mc::tools
