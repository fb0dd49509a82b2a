// armplan's public API in one header (link armplan::armplan). The parts:
//   core/        the generic Problem, its evaluation log, InputError
//   model/       the planar arm: kinematics, inverse kinematics, dynamics
//   trajectory/  the scenario, the via-point trajectory, the trajectory problem
//   suite/, io/  the problem suite; scenario files and name resolution
//   optimizers/  Optimizer (minimize), parameters, the registry, chains
//   ga/          the paper's genetic algorithm
//   solvers/     the registry of every built solver (make_solver, register_solver)
//   bench/       bench records, their re-check, aggregates, tables, IOHprofiler export
//   runner/      running a bench (threads, worker processes, MPI)
//   solution/    solution.json and trajectory.csv
#pragma once

#include "armplan/core/capabilities.hpp"
#include "armplan/core/evaluation_log.hpp"
#include "armplan/core/input_error.hpp"
#include "armplan/core/problem.hpp"
#include "armplan/model/robot.hpp"
#include "armplan/trajectory/scenario.hpp"
#include "armplan/trajectory/simd_arch.hpp"
#include "armplan/trajectory/trajectory.hpp"
#include "armplan/trajectory/trajectory_problem.hpp"
#include "armplan/suite/suite.hpp"
#include "armplan/io/scenario_yaml.hpp"
#include "armplan/optimizers/chain.hpp"
#include "armplan/optimizers/optimizer.hpp"
#include "armplan/optimizers/params.hpp"
#include "armplan/optimizers/registry.hpp"
#include "armplan/ga/ga.hpp"
#include "armplan/solvers/solvers.hpp"
#include "armplan/bench/bench.hpp"
#include "armplan/bench/ioh.hpp"
#include "armplan/bench/references.hpp"
#include "armplan/bench/stats.hpp"
#include "armplan/bench/tables.hpp"
#include "armplan/runner/runner.hpp"
#include "armplan/solution/solution.hpp"
