// mcinfo: describes a .mcs stream (header, frames, sizes, metadata) and, with --check,
// decodes every frame to verify it (README.md, "mcinfo").
#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "codec/decoder.h"
#include "tools/tool_common.h"

namespace mc::tools {
namespace {

constexpr const char* kTool = "mcinfo";

struct Options {
  std::string input;
  bool json = false;
  bool check = false;
};

// JSON names the frame type as mcenc --json does ("key", "predicted"); the text table uses
// one letter ("K", "P").
const char* type_name(fmt::FrameType t) {
  return t == fmt::FrameType::kKeyframe ? "key" : "predicted";
}

// `minor` is the stream's format minor version (1.0 streams stay 1.0 whatever this library
// writes).
nlohmann::json describe(const Decoder& d, uint16_t minor, uint64_t file_bytes) {
  const fmt::SequenceHeader& h = d.header();
  nlohmann::json frames = nlohmann::json::array();
  uint64_t vertices = 0, payload = 0;
  for (const fmt::FrameInfo& f : d.frames()) {
    frames.push_back({{"index", f.index},
                      {"type", type_name(f.type)},
                      {"reference", f.reference},
                      {"vertices", f.vertex_count},
                      {"triangles", f.triangle_count},
                      {"offset", f.offset},
                      {"bytes", f.size}});
    vertices += f.vertex_count;
    payload += f.size;
  }
  nlohmann::json j = {
      {"format_version", std::to_string(fmt::kFormatMajor) + "." + std::to_string(minor)},
      {"encoder", h.encoder},
      {"settings", h.settings},
      {"frame_count", h.frame_count},
      {"frame_rate", h.frame_rate_num == 0 ? 0.0 : double(h.frame_rate_num) / h.frame_rate_den},
      {"bbox_min", h.bbox_min},
      {"bbox_max", h.bbox_max},
      {"qp", h.quantization_bits},
      {"cl", h.compression_level},
      {"gop", h.gop},
      {"bytes", file_bytes},
      {"frame_chunk_bytes", payload},
      {"bits_per_vertex", vertices ? 8.0 * double(file_bytes) / double(vertices) : 0.0},
      {"frames", frames}};
  if (d.metadata()) j["metadata"] = *d.metadata();
  return j;
}

void print_text(const nlohmann::json& j) {
  std::printf("format %s, encoder %s\n", j["format_version"].get<std::string>().c_str(),
              j["encoder"].get<std::string>().c_str());
  std::printf("frames %u, frame rate %g, qp %d, cl %d\n", j["frame_count"].get<unsigned>(),
              j["frame_rate"].get<double>(), j["qp"].get<int>(), j["cl"].get<int>());
  const auto bmin = j["bbox_min"], bmax = j["bbox_max"];
  std::printf("bbox [%g %g %g] - [%g %g %g]\n", bmin[0].get<double>(), bmin[1].get<double>(),
              bmin[2].get<double>(), bmax[0].get<double>(), bmax[1].get<double>(),
              bmax[2].get<double>());
  std::printf("size %llu bytes, %.2f bits/vertex\n", j["bytes"].get<unsigned long long>(),
              j["bits_per_vertex"].get<double>());
  std::printf("\n%6s %4s %6s %9s %9s %10s %10s\n", "frame", "type", "ref", "vertices",
              "triangles", "offset", "bytes");
  for (const auto& f : j["frames"])
    std::printf("%6u %4s %6u %9u %9u %10llu %10llu\n", f["index"].get<unsigned>(),
                f["type"] == "key" ? "K" : "P", f["reference"].get<unsigned>(),
                f["vertices"].get<unsigned>(), f["triangles"].get<unsigned>(),
                f["offset"].get<unsigned long long>(), f["bytes"].get<unsigned long long>());
  if (j.contains("metadata"))
    std::printf("\nmetadata: %s\n", j["metadata"].get<std::string>().c_str());
}

Status run(const Options& o) {
  MC_ASSIGN_OR_RETURN(Decoder decoder, Decoder::open_file(o.input));
  // The Decoder does not expose the stream's minor version; the container reader does (it
  // reads only the header, footer, sequence header and index again).
  MC_ASSIGN_OR_RETURN(fmt::ContainerReader container, fmt::ContainerReader::open_file(o.input));
  std::error_code ec;
  const uint64_t bytes = std::filesystem::file_size(o.input, ec);
  const nlohmann::json j = describe(decoder, container.format_minor(), ec ? 0 : bytes);
  if (o.json)
    std::printf("%s\n", j.dump(2).c_str());
  else
    print_text(j);
  if (o.check) {
    for (uint32_t i = 0; i < decoder.frame_count(); ++i) {
      auto mesh = decoder.decode_frame(i);
      if (!mesh.ok()) return mesh.status().with_context(o.input);
    }
    if (!o.json) std::printf("\ncheck: all %u frames decode\n", decoder.frame_count());
  }
  return Status();
}

}  // namespace
}  // namespace mc::tools

int main(int argc, char** argv) {
  using namespace mc::tools;
  Options o;
  CLI::App app{"mcinfo: describe a .mcs stream"};
  app.add_option("input", o.input, "input .mcs file")->required();
  app.add_flag("--json", o.json, "machine-readable output");
  app.add_flag("--check", o.check, "decode every frame; exit 3 on the first corrupt one");
  return run_tool(kTool, app, argc, argv, [&] { return run(o); });
}
