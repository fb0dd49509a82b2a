// libFuzzer target: the scenario loader (parse_scenario_yaml, with validate()).
// Oracle: an accepted scenario written back as YAML reads back to the same
// YAML (a fixed point), and its problem evaluates to a number, not NaN.
#include <cstddef>
#include <cstdint>
#include <string>

#include "armplan/core/input_error.hpp"
#include "armplan/io/scenario_yaml.hpp"
#include "tests/fuzz/fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace armplan;
  if (size > limits::kMaxFileBytes) return 0;  // refused unread by load_scenario_file
  const std::string text(reinterpret_cast<const char*>(data), size);
  Scenario s;
  try {
    s = parse_scenario_yaml(text, "fuzz.yaml");
  } catch (const InputError&) {
    return 0;
  }
  const std::string yaml = scenario_to_yaml(s);
  Scenario back;
  try {
    back = parse_scenario_yaml(yaml, "fuzz.yaml (written back)");
  } catch (const InputError& e) {
    fuzz::finding(std::string("armplan cannot read back what it wrote: ") + e.what());
  }
  if (scenario_to_yaml(back) != yaml) fuzz::finding("the scenario written back reads as another one");
  if (fuzz::cheap(s)) fuzz::evaluate_centre(s);
  return 0;
}
