// armplan report BENCHDIR: one self-contained report.html of a bench folder:
// the headline, the ranking, every scenario's table (intervals, significance
// marks, the three cost axes), the aggregated runtime ECDFs, the scaling and
// the per-scenario figures (SVG from gnuplot, inlined), the references used,
// the machine and the armplan version. Made from runs.jsonl by the bench's own
// aggregates, as summary.md is.
#pragma once

#include <string>

namespace armplan {

struct HtmlReportOptions {
  // Per-scenario figures (convergence, ECDF) for every scenario when the
  // bench has at most this many, else for the paper family only (the
  // aggregated figures cover the rest; armplan plot draws them all).
  int max_scenario_figures = 12;
};

struct HtmlReportResult {
  std::string path;
  int tables = 0, figures = 0;  // what the file holds
};

// Writes `out` (default BENCHDIR/report.html) through a temporary file: a
// failure leaves no partial report. Needs gnuplot for the figures; without
// it the report holds the tables and says that figures are missing.
HtmlReportResult write_html_report(const std::string& bench_dir, const std::string& out = "",
                                   const HtmlReportOptions& options = {});

}  // namespace armplan
