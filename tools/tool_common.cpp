#include "tools/tool_common.h"

#include <unistd.h>

#include <cstdio>

#include "format/file_io.h"

namespace mc::tools {

int report_failure(const char* tool, const Status& status) {
  std::fprintf(stderr, "%s: error: %s\n", tool, status.to_string().c_str());
  return tool_exit_code(status.code());
}

int parse_command_line(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);  // prints help or the usage error
    return code == 0 ? 0 : 1;
  }
  return -1;
}

int run_tool(const char* tool, CLI::App& app, int argc, char** argv,
             const std::function<Status()>& run) {
  const int parsed = parse_command_line(app, argc, argv);
  if (parsed >= 0) return parsed;
  fmt::remove_temporary_files_on_signals();  // Ctrl-C leaves no "<output>.tmp-*" behind
  const Status status = run();
  return status.ok() ? 0 : report_failure(tool, status);
}

Progress::Progress(const char* label, uint64_t total)
    : label_(label), total_(total), enabled_(::isatty(2) == 1 && total > 1) {}

Progress::~Progress() {
  if (enabled_) std::fprintf(stderr, "\r\033[K");
}

void Progress::update(uint64_t done) {
  if (!enabled_) return;
  constexpr int kWidth = 40;
  const int filled = total_ ? int(kWidth * done / total_) : kWidth;
  std::fprintf(stderr, "\r%s [%.*s%*s] %llu/%llu", label_, filled,
               "########################################", kWidth - filled, "",
               static_cast<unsigned long long>(done), static_cast<unsigned long long>(total_));
  std::fflush(stderr);
}

}  // namespace mc::tools
