// bench_mesh_io: throughput of the mesh readers and writers (codec/mesh_io.h). Reads the OBJ
// frames of the real corpus (../shared/corpus/real/*) from memory and prints MB/s, compares
// with Draco's own OBJ decoder on the same bytes, then generates a ~100 MB OBJ and times
// reading it and writing/reading it back as OBJ, PLY and GLB. Build in Release.
//
// Usage: bench_mesh_io [--size-mb N] [--tmp DIR] [corpus_dir...]
// Rates are per CPU second of the benchmark thread (wall-clock rates in parentheses): the
// development machine is shared, and wall time there mostly measures the neighbours.
#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <string>
#include <vector>

#include "codec/mesh_io.h"
#include "draco/core/decoder_buffer.h"
#include "draco/io/obj_decoder.h"
#include "draco/mesh/mesh.h"
#include "format/file_io.h"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + double(ts.tv_nsec) * 1e-9;
}

// Best of `runs` timings of `f`, in CPU seconds of this thread: on a shared machine wall time
// mostly measures the other processes. The best wall time is kept in `wall` for the record.
template <typename F>
double best_of(int runs, F&& f, double* wall = nullptr) {
  double best = 1e300, best_wall = 1e300;
  for (int r = 0; r < runs; ++r) {
    const auto t = Clock::now();
    const double c = thread_cpu_seconds();
    f();
    best = std::min(best, thread_cpu_seconds() - c);
    best_wall = std::min(best_wall, seconds_since(t));
  }
  if (wall) *wall = best_wall;
  return best;
}

std::vector<std::string> obj_files(const fs::path& dir) {
  std::vector<std::string> files;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.path().extension() == ".obj") files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

void bench_corpus(const fs::path& dir) {
  std::vector<std::string> texts;
  size_t bytes = 0;
  for (const std::string& f : obj_files(dir)) {
    auto data = mc::fmt::read_file(f);
    if (!data.ok()) continue;
    texts.emplace_back(data->begin(), data->end());
    bytes += texts.back().size();
  }
  if (texts.empty()) {
    std::printf("%s: no OBJ files, skipped\n", dir.string().c_str());
    return;
  }
  size_t triangles = 0;
  double wall = 0;
  const double ours = best_of(3, [&] {
    triangles = 0;
    for (const std::string& t : texts) {
      auto m = mc::read_obj_text(t, "bench");
      if (m.ok()) triangles += m->triangle_count();
    }
  }, &wall);
  const double draco = best_of(3, [&] {
    for (const std::string& t : texts) {
      draco::DecoderBuffer buffer;
      buffer.Init(t.data(), t.size());
      draco::Mesh mesh;
      draco::ObjDecoder decoder;
      (void)decoder.DecodeFromBuffer(&buffer, &mesh);
    }
  });
  std::printf("%s: %zu files, %.1f MB, %zu triangles: read_obj_text %.1f MB/s (wall %.1f), "
              "draco::ObjDecoder %.1f MB/s\n",
              dir.filename().string().c_str(), texts.size(), double(bytes) / 1e6, triangles,
              double(bytes) / 1e6 / ours, double(bytes) / 1e6 / wall,
              double(bytes) / 1e6 / draco);
}

// std::from_chars(float) alone on 9-digit decimals, to see whether it needs a fast path.
void bench_from_chars() {
  std::string text;
  char buf[32];
  constexpr int kCount = 4000000;
  for (int i = 0; i < kCount; ++i) {
    const int n = std::snprintf(buf, sizeof buf, "%.9f ", std::sin(i * 0.001) * 3.0);
    text.append(buf, size_t(n));
  }
  double sum = 0;
  const double t = best_of(3, [&] {
    sum = 0;
    const char* p = text.data();
    const char* end = p + text.size();
    while (p < end) {
      float f = 0;
      p = std::from_chars(p, end, f).ptr + 1;
      sum += f;
    }
  });
  std::printf("std::from_chars(float): %.1f M floats/s, %.1f MB/s (checksum %.3f)\n",
              kCount / t / 1e6, double(text.size()) / 1e6 / t, sum);
}

// A wavy grid with 9-digit coordinates, about `target_mb` MB of OBJ text.
std::string generate_obj(double target_mb) {
  const size_t side = size_t(std::sqrt(target_mb * 1e6 / 85.0)) + 2;
  std::string text;
  text.reserve(size_t(target_mb * 1.1e6));
  char line[128];
  for (size_t y = 0; y < side; ++y) {
    for (size_t x = 0; x < side; ++x) {
      const double u = double(x) / double(side), v = double(y) / double(side);
      const int n = std::snprintf(line, sizeof line, "v %.9f %.9f %.9f\n", u * 2 - 1, v * 2 - 1,
                                  0.25 * std::sin(u * 31.4) * std::cos(v * 17.3));
      text.append(line, size_t(n));
    }
  }
  for (size_t y = 0; y + 1 < side; ++y) {
    for (size_t x = 0; x + 1 < side; ++x) {
      const size_t a = y * side + x + 1, b = a + 1, c = a + side, d = c + 1;
      const int n = std::snprintf(line, sizeof line, "f %zu %zu %zu\nf %zu %zu %zu\n", a, b, d, a,
                                  d, c);
      text.append(line, size_t(n));
    }
  }
  return text;
}

double file_mb(const std::string& path) {
  std::error_code ec;
  return double(fs::file_size(path, ec)) / 1e6;
}

void bench_generated(double target_mb, const fs::path& tmp) {
  const std::string text = generate_obj(target_mb);
  const double mb = double(text.size()) / 1e6;
  mc::Mesh mesh;
  double wall = 0;
  const double t_read = best_of(3, [&] {
    auto m = mc::read_obj_text(text, "generated.obj");
    if (m.ok()) mesh = std::move(m).value();
  }, &wall);
  std::printf("generated OBJ %.1f MB, %zu vertices, %zu triangles: read_obj_text %.1f MB/s "
              "(wall %.1f)\n", mb, mesh.vertex_count(), mesh.triangle_count(), mb / t_read,
              mb / wall);
  struct Case {
    const char* ext;
    mc::Status (*write)(const std::string&, const mc::Mesh&);
  };
  const Case cases[] = {
      {".obj", [](const std::string& p, const mc::Mesh& m) { return mc::write_obj(p, m); }},
      {".ply", [](const std::string& p, const mc::Mesh& m) { return mc::write_ply(p, m); }},
      {".glb", [](const std::string& p, const mc::Mesh& m) { return mc::write_glb(p, m); }},
  };
  for (const Case& c : cases) {
    const std::string path = (tmp / (std::string("bench_mesh_io") + c.ext)).string();
    mc::Status status;
    const double t_write = best_of(1, [&] { status = c.write(path, mesh); });
    if (!status.ok()) {
      std::printf("%s write failed: %s\n", c.ext, status.to_string().c_str());
      continue;
    }
    size_t tris = 0;
    const double t_back = best_of(2, [&] {
      auto m = mc::read_mesh(path);
      tris = m.ok() ? m->triangle_count() : 0;
    });
    const double size = file_mb(path);
    std::printf("  %s: %.1f MB, write %.2f CPU s (%.1f MB/s), read_mesh %.2f CPU s (%.1f MB/s)%s\n",
                c.ext, size, t_write, size / t_write, t_back, size / t_back,
                tris == mesh.triangle_count() ? "" : "  READ-BACK MISMATCH");
    fs::remove(path);
  }
}

}  // namespace

int main(int argc, char** argv) {
  double size_mb = 100;
  fs::path tmp = fs::temp_directory_path();
  std::vector<fs::path> dirs;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--size-mb" && i + 1 < argc) size_mb = std::atof(argv[++i]);
    else if (a == "--tmp" && i + 1 < argc) tmp = argv[++i];
    else dirs.emplace_back(a);
  }
#ifdef MC_SHARED_DIR
  if (dirs.empty()) {
    for (const char* d : {"tvmc-collision", "horse-gallop"}) {
      dirs.push_back(fs::path(MC_SHARED_DIR) / "corpus" / "real" / d);
    }
  }
#endif
  bench_from_chars();
  for (const fs::path& d : dirs) bench_corpus(d);
  if (size_mb > 0) bench_generated(size_mb, tmp);
  return 0;
}
