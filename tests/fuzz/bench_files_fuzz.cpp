// libFuzzer target: the other files of a bench folder, each input given to
// every reader (parse_config: config.json; parse_cost_weights:
// cost_weights.json; parse_references: references.json, which resolves each
// instance and re-evaluates its point). Oracle: only InputError escapes; a
// configuration that is read writes back (config_json) to one that reads
// back the same.
#include <cstddef>
#include <cstdint>
#include <string>

#include "armplan/bench/bench.hpp"
#include "armplan/bench/references.hpp"
#include "armplan/core/input_error.hpp"
#include "tests/fuzz/fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace armplan;
  using namespace armplan::bench;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const Config c = parse_config(text, "fuzz/config.json");
    const std::string again = config_json(c).dump();
    Config back;
    try {
      back = parse_config(again, "fuzz/config.json (written back)");
    } catch (const InputError& e) {
      fuzz::finding(std::string("armplan cannot read back the configuration it accepted: ") + e.what());
    }
    if (config_json(back).dump() != again) fuzz::finding("the configuration reads back as another one");
  } catch (const InputError&) {
  }
  try {
    for (const auto& [scenario, w] : parse_cost_weights(text, "fuzz/cost_weights.json"))
      if (!(w.smooth_value > 0 && w.smooth_derivatives > 0)) fuzz::finding("a weight not positive");
  } catch (const InputError&) {
  }
  try {
    parse_references(text, "fuzz/references.json");
  } catch (const InputError&) {
  }
  return 0;
}
