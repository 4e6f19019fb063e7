#include "boards/sim/plant/exo.hpp"

#include <cmath>

namespace exo::sim {

std::array<double, 2> Exo::gravity_nm() const {
  return control::exo_gravity<double>(p.geom, s.theta_rad[0], s.theta_rad[1]);
}

}  // namespace exo::sim
