#pragma once

namespace armplan {

// Number of hardware threads (at least 1).
int hardware_threads();

}  // namespace armplan
