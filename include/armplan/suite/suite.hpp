// The problem suite (COCO's functions x instances x dimensions, for this
// problem): families of instances, each a full Scenario that passes
// validate(), reproducible from its id "family/parameter/instance". Nothing
// downstream knows a scenario came from a generator.
//
// Version 1 (suite "armplan-v1", 82 instances; suites/armplan-v1.yaml lists
// them with a fingerprint of each generated scenario, so that a change of a
// generator is caught):
//  paper/free, paper/obstacle        the paper's two case studies (9 genes)
//  obstacles/k1..k3/1..5             the paper arm and task with k circles,
//                                    radius 0.15-0.4 m, in the sector the tip
//                                    sweeps from start to goal (9 genes)
//  arms/n2..n5/1..5                  n equal links of total reach 2.5 m,
//                                    1 kg/m at the tips, torque limits 1.5x
//                                    the torque that holds the arm out
//                                    straight; start and goal drawn in reach
//                                    (6, 9, 12, 15 genes)
//  via/m1..m3-free|obstacle/1..5     the paper arm with m_p via points, free
//                                    and with the paper obstacle; start and
//                                    goal drawn (9, 16, 23 genes)
//  payload/x1..x3/1..5               tip mass 0.5 kg times x with the paper's
//                                    torque limits; start and goal drawn and
//                                    holdable at rest (9 genes)
// Draws use armplan's portable RNG seeded by a hash of the id; an obstacle
// that touches the base, the start posture, or every goal posture (over the
// redundancy bounds) is redrawn, as is a task whose start or goal cannot be
// held at rest.
#pragma once

#include <string>
#include <vector>

#include "armplan/trajectory/scenario.hpp"

namespace armplan {

struct SuiteEntry {
  std::string id;         // "obstacles/k2/3"
  std::string family;     // "obstacles"
  std::string parameter;  // "k2"
  int instance = 0;       // 1-based; 0 for the paper's two
};

std::vector<std::string> suite_names();  // {"armplan-v1"}
// The instances of a suite, in order; throws InputError for an unknown suite.
std::vector<SuiteEntry> suite_entries(const std::string& suite);
// Whether `id` names a suite instance (of any family and parameter).
bool is_suite_instance(const std::string& id);
// The instance's scenario, validated; throws InputError for an unknown id.
Scenario suite_instance(const std::string& id);
// FNV-1a of a text, as 16 hex digits (fingerprints in suites/*.yaml).
std::string fingerprint(const std::string& text);

}  // namespace armplan
