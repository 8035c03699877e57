// The bench's output: Pareto marking, the JSON rows and the printed table.
#include <cmath>
#include <cstdio>
#include <sstream>

#include "bench/bench.h"

namespace plenillum {

namespace {

bool has(double v) { return !std::isnan(v); }

// a beats b: at least as good in both, strictly better in one.
bool dominates(double cost_a, double psnr_a, double cost_b, double psnr_b) {
  return cost_a <= cost_b && psnr_a >= psnr_b && (cost_a < cost_b || psnr_a > psnr_b);
}

nlohmann::json number(double v) { return has(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

std::string cell(double v, const char* format) {
  if (!has(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

}  // namespace

void mark_pareto(std::vector<BenchRow>& rows) {
  for (auto& a : rows) {
    if (a.group != "method" || !has(a.ms) || !has(a.psnr_db)) continue;
    a.pareto = a.pareto_bytes = true;
    for (const auto& b : rows) {
      if (&a == &b || b.group != "method" || !has(b.ms) || !has(b.psnr_db)) continue;
      if (dominates(b.ms, b.psnr_db, a.ms, a.psnr_db)) a.pareto = false;
      if (has(b.bytes) && dominates(b.bytes, b.psnr_db, a.bytes, a.psnr_db)) a.pareto_bytes = false;
    }
  }
}

nlohmann::json to_json(const BenchReport& report) {
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& r : report.rows)
    rows.push_back({{"name", r.name},
                    {"ms", number(r.ms)},
                    {"psnr_db", number(r.psnr_db)},
                    {"bytes", number(r.bytes)},
                    {"bound_ms", number(r.bound_ms)},
                    {"group", r.group},
                    {"pareto", r.pareto},
                    {"pareto_bytes", r.pareto_bytes},
                    {"note", r.note}});
  return {{"machine", report.machine},
          {"read_bandwidth_gb_s", report.bandwidth.bytes_per_second / 1e9},
          {"bandwidth_buffer_bytes", report.bandwidth.buffer_bytes},
          {"threads", report.bandwidth.threads},
          {"summary", report.summary},
          {"rows", rows}};
}

std::string format_table(const BenchReport& report) {
  std::ostringstream out;
  char line[512];
  std::string group;
  for (const auto& r : report.rows) {
    if (r.group != group) {
      group = r.group;
      std::snprintf(line, sizeof line, "\n== %s\n%-52s %10s %8s %12s %9s %6s %s\n", group.c_str(),
                    "name", "ms", "PSNR dB", "bytes", "bound ms", "×bound", "");
      out << line;
    }
    std::string ratio = has(r.ms) && has(r.bound_ms) && r.bound_ms > 0
                            ? cell(r.ms / r.bound_ms, "%.2f")
                            : "-";
    std::string flags = std::string(r.pareto ? "P" : "") + (r.pareto_bytes ? "B" : "");
    std::snprintf(line, sizeof line, "%-52s %10s %8s %12s %9s %6s %-2s %s\n", r.name.c_str(),
                  cell(r.ms, "%.3f").c_str(), cell(r.psnr_db, "%.2f").c_str(),
                  cell(r.bytes, "%.0f").c_str(), cell(r.bound_ms, "%.3f").c_str(), ratio.c_str(),
                  flags.c_str(), r.note.c_str());
    out << line;
  }
  out << "\nP: on the ms–PSNR Pareto front; B: on the bytes–PSNR front (method rows)\n";
  out << "summary: " << report.summary.dump(1) << "\n";
  return out.str();
}

}  // namespace plenillum
