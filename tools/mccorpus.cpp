// mccorpus: writes a synthetic corpus sequence (see corpus/generator.h).
//   mccorpus KIND -o OUTDIR [--frames N] [--resolution R] [--seed S] [--format obj|ply]
// KIND is static, rigid, blobs, splash, torus or cube. Exit codes as in base/status.h.
#include <CLI/CLI.hpp>
#include <tbb/global_control.h>

#include <cstdio>
#include <string>

#include "corpus/extract.h"
#include "corpus/generator.h"

int main(int argc, char** argv) {
  CLI::App app{"mccorpus: deterministic synthetic mesh sequences with changing connectivity"};
  std::string kind_name, out_dir, format = "obj";
  mc::corpus::GeneratorOptions options;
  app.add_option("kind", kind_name, "static, rigid, blobs, splash, torus or cube")->required();
  app.add_option("-o,--output", out_dir, "output directory (created when missing)")->required();
  app.add_option("--frames", options.frames, "number of frames")->check(CLI::Range(1u, mc::corpus::kMaxFrames));
  app.add_option("--resolution", options.resolution, "voxels per axis across [-1, 1]^3")
      ->check(CLI::Range(mc::corpus::kMinResolution, mc::corpus::kMaxResolution));
  app.add_option("--seed", options.seed, "seed of the shape and motion parameters");
  app.add_option("--format", format, "frame file format")->check(CLI::IsMember({"obj", "ply"}));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 1;
  }
  mc::StatusOr<mc::corpus::Kind> kind = mc::corpus::parse_kind(kind_name);
  if (!kind.ok()) {
    std::fprintf(stderr, "mccorpus: %s\n", kind.status().to_string().c_str());
    return mc::tool_exit_code(kind.status().code());
  }
  options.kind = *kind;
  options.format = format == "ply" ? mc::corpus::FileFormat::kPly : mc::corpus::FileFormat::kObj;
  // One thread: the frames do not depend on it, but the tool stays gentle on shared machines.
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 1);
  const mc::Status status = mc::corpus::write_sequence(options, out_dir);
  if (!status.ok()) {
    std::fprintf(stderr, "mccorpus: %s\n", status.to_string().c_str());
    return mc::tool_exit_code(status.code());
  }
  return 0;
}
