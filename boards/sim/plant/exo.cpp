#include "boards/sim/plant/exo.hpp"

#include <cstring>

namespace exo::sim {

std::array<double, 2> Exo::gravity_nm() const {
  // Bitwise: any difference (a changed bit pattern, padding) only costs a rebuild.
  if (std::memcmp(&model_geom_, &p.geom, sizeof(ExoGeometry)) != 0) {
    model_ = control::ExoModel<double>(p.geom);
    model_geom_ = p.geom;
  }
  return model_.gravity(s.theta_rad[0], s.theta_rad[1]);
}

}  // namespace exo::sim
