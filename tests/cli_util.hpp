// Helpers of the tests of the armplan command: running it, an error's shape,
// fresh folders of the CLI tests.
#pragma once

#include "command_util.hpp"

namespace armplan::testing_util {

inline fs::path fresh(const std::string& name) { return armplan::testing_util::fresh_path("cli", name); }

}  // namespace armplan::testing_util
