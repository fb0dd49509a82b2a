// armplan report: the HTML file, loaded in a real browser (Debian's headless
// Chromium), holds every table and figure it promises, every figure rendered
// (an SVG with a box and drawn paths) and no broken image; its numbers are
// those of the references file and of summary.md.
#include <gtest/gtest.h>

#include <cstdio>
#include <iomanip>
#include <sstream>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include "app/html_report.hpp"
#include "armplan/bench/bench.hpp"
#include "armplan/runner/runner.hpp"
#include "armplan/bench/references.hpp"
#include "armplan/core/input_error.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;
using namespace armplan;
using armplan::testing_util::slurp;

namespace {

// The DOM after load, as headless Chromium serializes it.
std::string rendered_dom(const fs::path& html, const fs::path& profile) {
  const std::string cmd = "chromium --headless --no-sandbox --disable-gpu --user-data-dir=" +
                          profile.string() + " --virtual-time-budget=10000 --dump-dom 'file://" +
                          fs::absolute(html).string() + "' 2>/dev/null";
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return out;
  char buf[65536];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  pclose(p);
  return out;
}

std::string body_attr(const std::string& dom, const std::string& name) {
  const std::regex re("<body[^>]*data-" + name + "=\"([^\"]*)\"");
  std::smatch m;
  return std::regex_search(dom, m, re) ? m[1].str() : "";
}

}  // namespace

TEST(Report, RendersInChromiumWithEveryTableAndFigure) {
  ASSERT_EQ(std::system("command -v chromium >/dev/null 2>&1"), 0)
      << "Debian's chromium is needed for this test (README: set-up)";
  const fs::path dir = armplan::testing_util::fresh_path("report", "bench");
  bench::Config c;
  // Two dimensions (6 and 9 genes), so that the scaling figures are drawn.
  c.scenarios = {"paper/free", "arms/n2/1"};
  // Ipopt reaches 1% on arms/n2/1 within the budget: scaling has a point.
  c.solvers = {"ipopt", "random"};
  c.seeds = 2;
  c.budget = 400;
  c.out = dir.string();
  c.references = std::string(ARMPLAN_SOURCE_DIR) + "/suites/armplan-v1-references.json";
  std::ostringstream sink;
  bench::run(c, sink);
  const HtmlReportResult r = write_html_report(dir.string());
  // Tables: the ranking, one per scenario, the references. Figures: the
  // aggregated ECDF over both on 3 axes (a family of one instance has none of
  // its own), 2 scaling figures, convergence and ECDF per scenario.
  EXPECT_EQ(r.tables, 1 + 2 + 1);
  EXPECT_EQ(r.figures, 3 + 2 + 2 * 2);
  const std::string dom = rendered_dom(r.path, dir / "chromium-profile");
  ASSERT_FALSE(dom.empty()) << "chromium printed no DOM";
  EXPECT_EQ(body_attr(dom, "tables"), std::to_string(r.tables));
  EXPECT_EQ(body_attr(dom, "figures"), std::to_string(r.figures));
  EXPECT_EQ(body_attr(dom, "rendered"), std::to_string(r.figures));
  EXPECT_EQ(body_attr(dom, "broken"), "0");
  EXPECT_EQ(dom.find("data-rendered=\"no\""), std::string::npos);
  // Each scenario's section and table rows, f_ref from the references file.
  const auto refs = bench::load_references(c.references);
  for (const std::string& s : c.scenarios) {
    EXPECT_NE(dom.find(">" + s + "</h3>"), std::string::npos) << s;
    std::ostringstream f;
    f << "f_ref = " << std::fixed << std::setprecision(4) << refs.at(s).fitness << " (references)";
    EXPECT_NE(dom.find(f.str()), std::string::npos) << f.str();
  }
  EXPECT_NE(dom.find("<td>ipopt</td>"), std::string::npos);
  EXPECT_NE(dom.find("<td>random</td>"), std::string::npos);
  EXPECT_NE(dom.find("figures rendered, 0 broken"), std::string::npos);
  // The headline is summary.md's.
  const std::string md = slurp(dir / "summary.md");
  const size_t h = md.find(" has the best mean rank over the 2 scenarios");
  ASSERT_NE(h, std::string::npos) << md;
  const std::string winner = md.substr(md.rfind("**", h - 3) + 2, h - 2 - (md.rfind("**", h - 3) + 2));
  EXPECT_NE(dom.find("<strong>" + winner + "</strong> has the best mean rank"), std::string::npos)
      << winner;
  EXPECT_THROW(write_html_report((dir / "nothing").string()), InputError);

  // The check can fail: the first figure's SVG swapped for a missing image.
  std::string html = slurp(r.path);
  const size_t a = html.find("<svg"), b = html.find("</svg>", a);
  ASSERT_NE(b, std::string::npos);
  html.replace(a, b + 6 - a, "<img src=\"missing.png\">");
  const fs::path broken = dir / "broken.html";
  {
    std::ofstream f(broken);
    f << html;
  }
  const std::string dom2 = rendered_dom(broken, dir / "chromium-profile");
  EXPECT_EQ(body_attr(dom2, "rendered"), std::to_string(r.figures - 1));
  EXPECT_EQ(body_attr(dom2, "broken"), "2");  // the figure, and the image itself
}
