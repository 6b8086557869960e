// `mcmatch --sequence`: Table 6.1 and Fig. 6.1 of the thesis for any sequence (§5.2, ch. 6).
// Plot: a hand-written SVG (two small line charts); no plotting library is installed here and
// two polylines do not justify adding one (spec/MATCHING.md).
#include "tools/mcmatch_sequence.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <sstream>
#include <string>

#include "codec/frame_source.h"
#include "format/file_io.h"
#include "tools/mcmatch_common.h"
#include "tools/mcmatch_match.h"
#include "tools/tool_common.h"

namespace mc::tools {

void PersistenceTracker::add(const match::MatchResult& pair, size_t target_triangle_count) {
  std::vector<uint32_t> chain(target_triangle_count, 0), first(target_triangle_count, 0);
  for (const match::MatchedPatch& p : pair.patches) {
    uint32_t len = 1, len_first = pairs_ == 0 ? 1 : 0;
    for (uint32_t t : p.source_triangles) {
      if (t < chain_.size() && chain_[t]) len = std::max(len, chain_[t] + 1);
      if (t < chain_first_.size() && chain_first_[t]) len_first = std::max(len_first, chain_first_[t] + 1);
    }
    for (uint32_t t : p.target_triangles) {
      if (t >= target_triangle_count) continue;
      chain[t] = std::max(chain[t], len);
      first[t] = std::max(first[t], len_first);
    }
    result_.longest = std::max(result_.longest, len);
    result_.from_first = std::max(result_.from_first, len_first);
  }
  chain_ = std::move(chain);
  chain_first_ = std::move(first);
  ++pairs_;
}

namespace {

struct Row {
  size_t from = 0;
  double source_pct = 0, target_pct = 0, error_rel = 0;
  size_t patches = 0;
  double seconds = 0;
};

struct SequenceArgs {
  std::vector<std::string> inputs;
  std::string report, json, plot;
  MatchFlags flags;
};

std::string fixed(double v, int digits) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

std::string markdown(const std::vector<Row>& rows, const Persistence& per, const std::string& command) {
  std::ostringstream o;
  o << "Frames | Area source [%] | Area target [%] | Error [1e-9 diag^2] | Patches | Seconds\n";
  o << "---|---|---|---|---|---\n";
  Row mean;
  for (const Row& r : rows) {
    o << r.from << " & " << r.from + 1 << " | " << fixed(r.source_pct, 2) << " | " << fixed(r.target_pct, 2)
      << " | " << fixed(r.error_rel * 1e9, 2) << " | " << r.patches << " | " << fixed(r.seconds, 2) << "\n";
    mean.source_pct += r.source_pct, mean.target_pct += r.target_pct, mean.error_rel += r.error_rel;
    mean.patches += r.patches, mean.seconds += r.seconds;
  }
  const double n = double(std::max<size_t>(1, rows.size()));
  o << "Mean | " << fixed(mean.source_pct / n, 2) << " | " << fixed(mean.target_pct / n, 2) << " | "
    << fixed(mean.error_rel / n * 1e9, 2) << " | " << fixed(double(mean.patches) / n, 1) << " | "
    << fixed(mean.seconds / n, 2) << "\n\n";
  o << "Patch persistence: " << per.from_first << " pairs from the first pair, " << per.longest
    << " pairs longest chain (of " << rows.size() << ").\n";
  if (!command.empty()) o << "\nCommand: `" << command << "`\n";
  return o.str();
}

// Fig. 6.1: matched target area (top) and error (bottom) per frame pair.
std::string svg(const std::vector<Row>& rows) {
  const double w = 640, h = 220, left = 60, right = 20, top = 30, bottom = 40;
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << w << "\" height=\"" << 2 * h
    << "\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  auto chart = [&](double y0, const char* title, auto value, double vmax, const char* colour, int digits) {
    const double pw = w - left - right, ph = h - top - bottom;
    const size_t n = rows.size();
    auto x_of = [&](size_t i) { return left + (n > 1 ? pw * double(i) / double(n - 1) : pw / 2); };
    auto y_of = [&](double v) { return y0 + top + ph * (1.0 - (vmax > 0 ? v / vmax : 0.0)); };
    o << "<text x=\"" << left << "\" y=\"" << y0 + 18 << "\">" << title << "</text>\n";
    o << "<line x1=\"" << left << "\" y1=\"" << y0 + top + ph << "\" x2=\"" << left + pw << "\" y2=\"" << y0 + top + ph
      << "\" stroke=\"black\"/>\n<line x1=\"" << left << "\" y1=\"" << y0 + top << "\" x2=\"" << left << "\" y2=\""
      << y0 + top + ph << "\" stroke=\"black\"/>\n";
    for (int k = 0; k <= 4; ++k) {
      const double v = vmax * k / 4.0;
      o << "<text x=\"" << left - 6 << "\" y=\"" << y_of(v) + 4 << "\" text-anchor=\"end\">" << fixed(v, digits)
        << "</text>\n";
    }
    for (size_t i = 0; i < n; i += std::max<size_t>(1, n / 10))
      o << "<text x=\"" << x_of(i) << "\" y=\"" << y0 + top + ph + 16 << "\" text-anchor=\"middle\">" << rows[i].from + 1
        << "</text>\n";
    o << "<polyline fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"2\" points=\"";
    for (size_t i = 0; i < n; ++i) o << x_of(i) << "," << y_of(value(rows[i])) << " ";
    o << "\"/>\n";
    o << "<text x=\"" << left + pw / 2 << "\" y=\"" << y0 + h - 6 << "\" text-anchor=\"middle\">frame pair</text>\n";
  };
  chart(0, "matched target area (fraction)", [](const Row& r) { return r.target_pct / 100.0; }, 1.0, "#1f77b4", 2);
  double emax = 0;
  for (const Row& r : rows) emax = std::max(emax, r.error_rel * 1e9);
  chart(h, "error per area (1e-9 diag^2)", [](const Row& r) { return r.error_rel * 1e9; }, emax > 0 ? emax * 1.1 : 1.0,
        "#d62728", 1);
  o << "</svg>\n";
  return o.str();
}

Status run(const SequenceArgs& args, const std::string& command) {
  MC_ASSIGN_OR_RETURN(match::MatchOptions o, match_options(args.flags));
  MC_ASSIGN_OR_RETURN(std::vector<std::string> frames, expand_frame_inputs(args.inputs));
  if (frames.size() < 2) return invalid_argument("--sequence needs at least two frames");
  std::vector<Row> rows;
  PersistenceTracker persistence;
  nlohmann::json pairs = nlohmann::json::array();
  MC_ASSIGN_OR_RETURN(match::Surface a, load_surface(frames[0]));
  Progress progress("mcmatch", frames.size() - 1);
  for (size_t k = 1; k < frames.size(); ++k) {
    MC_ASSIGN_OR_RETURN(match::Surface b, load_surface(frames[k]));
    const auto t0 = std::chrono::steady_clock::now();
    MC_ASSIGN_OR_RETURN(match::MatchResult r, match::match_meshes(a, b, o));
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    persistence.add(r, b.triangle_count());
    rows.push_back({k - 1, 100 * r.source_area_fraction, 100 * r.target_area_fraction, r.error_per_area_rel,
                    r.patches.size(), s});
    nlohmann::json j = match_json(r);
    j.erase("patches");
    j["frames"] = {frames[k - 1], frames[k]};
    j["patch_count"] = r.patches.size();
    j["seconds"] = s;
    pairs.push_back(std::move(j));
    a = std::move(b);
    progress.update(k);
  }
  const Persistence per = persistence.result();
  const std::string table = markdown(rows, per, command);
  if (!args.report.empty()) MC_RETURN_IF_ERROR(fmt::write_file_atomic(args.report, table));
  else std::fputs(table.c_str(), stdout);
  if (!args.json.empty()) {
    double ms = 0, mt = 0, me = 0;
    for (const Row& r : rows) ms += r.source_pct, mt += r.target_pct, me += r.error_rel;
    const double n = double(rows.size());
    nlohmann::json j = {{"pairs", pairs},
                        {"mean_source_area_fraction", ms / 100 / n},
                        {"mean_target_area_fraction", mt / 100 / n},
                        {"mean_error_per_area_rel", me / n},
                        {"persistence", {{"from_first", per.from_first}, {"longest", per.longest}}}};
    MC_RETURN_IF_ERROR(fmt::write_file_atomic(args.json, j.dump(2) + "\n"));
  }
  if (!args.plot.empty()) MC_RETURN_IF_ERROR(fmt::write_file_atomic(args.plot, svg(rows)));
  return Status::ok_status();
}

}  // namespace

int run_sequence_command(int argc, char** argv) {
  CLI::App app("mcmatch --sequence INPUT...: match every consecutive frame pair; Table 6.1 and Fig. 6.1");
  SequenceArgs args;
  bool sequence = false;
  app.add_flag("--sequence", sequence, "Sequence mode")->required();
  app.add_option("INPUT", args.inputs, "Frames: a folder, a glob, a printf pattern or files")->required();
  app.add_option("--report", args.report, "Write the Markdown table here (default: stdout)");
  app.add_option("--json", args.json, "Write per-pair results, means and persistence as JSON");
  app.add_option("--plot", args.plot, "Write matched area and error per pair as SVG");
  add_match_flags(app, args.flags);
  std::string command = "mcmatch";
  for (int i = 1; i < argc; ++i) command += std::string(" ") + argv[i];
  return run_tool("mcmatch", app, argc, argv, [&] { return run(args, command); });
}

}  // namespace mc::tools
