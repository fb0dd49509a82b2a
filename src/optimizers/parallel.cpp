#include "optimizers/parallel.hpp"

#include <thread>

namespace armplan {

int hardware_threads() {
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : static_cast<int>(n);
}

}  // namespace armplan
