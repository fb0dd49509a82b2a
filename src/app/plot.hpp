// Figures with gnuplot: beside each figure its data and its .gp script, so a
// user can restyle it. Without gnuplot the data and scripts are still written.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "armplan/bench/bench.hpp"
#include "armplan/trajectory/trajectory_problem.hpp"

namespace armplan {

class StagedOutputs;

struct PlotOptions {
  int snapshots = 11;  // arm snapshots on the Cartesian path
  int frames = 60;     // frames of the animated GIF
  std::vector<std::filesystem::path> inputs;  // files the figures must never replace
};

struct PlotReport {
  std::vector<std::string> figures;  // written figure files
  std::vector<std::string> scripts;
  bool gnuplot = false;              // whether gnuplot was found and ran
  // A figure STEM: its script STEM.gp and STEM.svg (and STEM.png).
  void add(const std::string& stem, bool png = true) {
    scripts.push_back(stem + ".gp");
    figures.push_back(stem + ".svg");
    if (png) figures.push_back(stem + ".png");
  }
};

struct BenchPlotOptions {
  bool png = true;           // PNG beside each SVG
  bool per_scenario = true;  // each scenario's convergence, ECDF and criteria figures
  // When not empty: those figures for these scenarios only.
  std::vector<std::string> only_scenarios;
  // Files the figures must never replace, beside the bench folder's own.
  std::vector<std::filesystem::path> inputs;
};

// The paper's figures for one solution (figs. 4-11): Cartesian path with
// arm snapshots and obstacles to scale; joint angles, velocities and torques
// against time with the via points marked and the torque limits drawn; an
// animated GIF. Files go to `dir`.
PlotReport plot_solution(const TrajectoryProblem& problem, const std::vector<double>& x,
                         const std::string& title, const std::string& dir,
                         const PlotOptions& options = {});

// The bench figures from a bench folder: per scenario, convergence (median
// and quartile band per solver), the ECDF of runtimes to the targets, and a
// bar chart of the criteria (median over feasible runs) like the paper's
// fig. 12; across the scenarios, the aggregated runtime ECDFs per family and
// overall on each cost axis (ecdf_agg_GROUP_AXIS) and, with more than one
// dimension, aRT to 1% against the dimension (scaling_AXIS).
PlotReport plot_bench(const std::string& bench_dir, const std::string& dir,
                      const BenchPlotOptions& options = {});
// The same from an opened bench and its summaries (one per configured
// scenario, in order), for a caller that has them already (the report).
PlotReport plot_bench(const bench::BenchFolder& bench,
                      const std::vector<bench::ScenarioSummary>& summaries, const std::string& dir,
                      const BenchPlotOptions& options = {});

// A text as a gnuplot string literal (single-quoted, a quote doubled,
// control characters as spaces, invalid UTF-8 as '?'): never code.
std::string gnuplot_string(const std::string& text);

// Whether gnuplot is on the PATH.
bool have_gnuplot();

// Renders the report's scripts in the staging folder of `out` and adopts
// its figures (each checked whole); InputError naming a figure cut short.
void render(StagedOutputs& out, const PlotReport& rep);

// Runs gnuplot scripts written in `dir` there (one process, no shell);
// throws std::runtime_error with what gnuplot said when it fails.
void draw_gnuplot(const std::string& dir, const std::vector<std::string>& scripts);

}  // namespace armplan
