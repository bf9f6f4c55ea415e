// The engine's state in full precision, as the engine gives it and the run file stores it: named float64 and
// int64 arrays, opaque to the run file. Shared by the engine and the run file so that neither includes the
// other.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace debrislab {

struct Checkpoint {
  double time = 0.0;
  std::int64_t step = 0;
  std::map<std::string, std::vector<double>> reals;
  std::map<std::string, std::vector<std::int64_t>> integers;
};

}  // namespace debrislab
