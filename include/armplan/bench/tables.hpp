// The bench's tables as data (header, cells, a mark per row), rendered as
// Markdown in summary.md and as HTML in report.html from the same cells.
#pragma once

#include <string>
#include <vector>

#include "armplan/bench/bench.hpp"

namespace armplan::bench {

struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  // Per row: "best" (the scenario's best solver), "not_worse" (not
  // significantly worse at 0.05), "worse", "paper" (the paper's row), "".
  std::vector<std::string> marks;
};

// One scenario's table: statistics of the final fitness with the median's
// interval and the significance mark; successes and aRT at the shown targets
// on the evaluations axis, aRT to 1% on the fitness-equivalent and CPU axes,
// each with its interval; the paper's Table 1 row where it has one.
Table scenario_table(const ScenarioSummary& s);
// Mean rank over the scenarios with its interval.
Table ranking_table(const std::vector<Rank>& ranks);
// Per family (of at least two scenarios): the three solvers of the best mean
// rank within it, each with its mean rank and interval.
Table family_table(const std::vector<ScenarioSummary>& summaries);
// The headline as one sentence (Markdown emphasis on the winner).
std::string headline_text(const Headline& h);

// GitHub-flavoured Markdown; a "best" row's solver in bold.
std::string markdown(const Table& t);

}  // namespace armplan::bench
