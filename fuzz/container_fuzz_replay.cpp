// Replays files through the container fuzz target without libFuzzer, so the committed corpus
// (fuzz/corpus/container) runs under ctest in every build. Usage:
//   container_fuzz_replay <file or directory>...
// Exits 1 when no input file was found; a crash or sanitizer report fails the run.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "format/file_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

namespace {

std::vector<std::string> input_files(const char* arg) {
  std::vector<std::string> files;
  std::error_code ec;
  if (std::filesystem::is_directory(arg, ec)) {
    for (const auto& entry : std::filesystem::directory_iterator(arg, ec))
      if (entry.is_regular_file()) files.push_back(entry.path().string());
    std::sort(files.begin(), files.end());
  } else if (std::filesystem::is_regular_file(arg, ec)) {
    files.push_back(arg);
  }
  return files;
}

}  // namespace

int main(int argc, char** argv) {
  size_t count = 0;
  for (int i = 1; i < argc; ++i) {
    for (const std::string& path : input_files(argv[i])) {
      auto bytes = mc::fmt::read_file(path, uint64_t(1) << 26);
      if (!bytes.ok()) {
        std::fprintf(stderr, "%s\n", bytes.status().to_string().c_str());
        return 1;
      }
      LLVMFuzzerTestOneInput(bytes->data(), bytes->size());
      ++count;
    }
  }
  std::printf("replayed %zu inputs\n", count);
  return count > 0 ? 0 : 1;
}
