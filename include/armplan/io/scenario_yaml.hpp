// Scenario files (YAML). Every field is checked: a wrong type, a missing or
// unknown field or a bad value gives an InputError naming the file, the field
// and the value. Angles in files are in degrees (fields ending in _deg), or
// in radians where the value may be written with pi ("-pi", "pi/4", "2*pi").
#pragma once

#include <string>
#include <vector>

#include "armplan/trajectory/scenario.hpp"

namespace armplan {

Scenario load_scenario_file(const std::string& path);
Scenario parse_scenario_yaml(const std::string& text, const std::string& where);
// A built-in name ("paper-free"), a path to a YAML file, or a suite instance
// ("obstacles/k2/3", include/armplan/suite/suite.hpp; read through its YAML).
Scenario resolve_scenario(const std::string& name_or_path);
// A suite instance as scenario YAML (what `armplan suite show` prints).
std::string suite_instance_yaml(const std::string& id);
// The suite file (suites/NAME.yaml): every instance with its dimension and
// the fingerprint of its YAML, so that a changed generator is caught.
std::string suite_file_yaml(const std::string& suite);
// The scenario written back as YAML (every field, defaults included): its
// canonical definition.
std::string scenario_to_yaml(const Scenario& s);
// The fields in which two canonical definitions (scenario_to_yaml) differ,
// each as "robot.torque_limits: [45, 20, 5] -> [450, 200, 50]" (a field
// only one has: "-> (none)" or "(none) -> ..."), in the order they appear.
std::vector<std::string> definition_changes(const std::string& before, const std::string& after);

}  // namespace armplan
