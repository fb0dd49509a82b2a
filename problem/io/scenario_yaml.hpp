// Scenario files (YAML). Every field is checked: a wrong type, a missing or
// unknown field or a bad value gives an InputError naming the file, the field
// and the value. Angles in files are in degrees (fields ending in _deg), or
// in radians where the value may be written with pi ("-pi", "pi/4", "2*pi").
#pragma once

#include <string>

#include "problem/scenario.hpp"

namespace armplan {

Scenario load_scenario_file(const std::string& path);
Scenario parse_scenario_yaml(const std::string& text, const std::string& where);
// A built-in name ("paper-free") or a path to a YAML file.
Scenario resolve_scenario(const std::string& name_or_path);
// The scenario written back as YAML (every field, defaults included).
std::string scenario_to_yaml(const Scenario& s);

}  // namespace armplan
