// Replays files through a fuzz target without libFuzzer, so the committed corpus
// (fuzz/corpus/container) runs under ctest in every build. Linked with container_fuzz.cpp it
// is container_fuzz_replay, with decoder_fuzz.cpp decoder_fuzz_replay. Usage:
//   container_fuzz_replay <file or directory>...
// Exits 1 when no input file was found, or when a file's name states an expectation the reader
// does not meet: "valid_*" must open and read every frame; "truncated_*", "flipped_*",
// "corrupt_*" and "unsupported_*" must fail with a stream error. A crash or sanitizer report fails the run.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "format/container.h"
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

mc::Status open_and_read(const std::vector<uint8_t>& bytes) {
  auto source = mc::fmt::MemorySource::view(bytes);
  MC_ASSIGN_OR_RETURN(auto reader, mc::fmt::ContainerReader::open(
                                       std::make_unique<mc::fmt::MemorySource>(std::move(source))));
  for (uint32_t i = 0; i < reader.frames().size(); ++i)
    MC_RETURN_IF_ERROR(reader.read_frame(i).status());
  return mc::Status();
}

bool starts_with(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

// Checks the expectation in the file's name, if any.
bool meets_expectation(const std::string& path, const std::vector<uint8_t>& bytes) {
  const std::string name = std::filesystem::path(path).filename().string();
  const bool must_pass = starts_with(name, "valid_");
  const bool must_fail = starts_with(name, "truncated_") || starts_with(name, "flipped_") ||
                         starts_with(name, "corrupt_") || starts_with(name, "unsupported_");
  if (!must_pass && !must_fail) return true;
  const mc::Status s = open_and_read(bytes);
  if (must_pass && !s.ok()) {
    std::fprintf(stderr, "%s: expected to decode: %s\n", path.c_str(), s.to_string().c_str());
    return false;
  }
  const bool stream_error = s.code() == mc::StatusCode::kCorruptStream ||
                            s.code() == mc::StatusCode::kUnsupportedVersion ||
                            s.code() == mc::StatusCode::kLimitExceeded;
  if (must_fail && !stream_error) {
    std::fprintf(stderr, "%s: expected a stream error, got %s\n", path.c_str(),
                 s.to_string().c_str());
    return false;
  }
  return true;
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
      if (!meets_expectation(path, *bytes)) return 1;
      ++count;
    }
  }
  std::printf("replayed %zu inputs\n", count);
  return count > 0 ? 0 : 1;
}
