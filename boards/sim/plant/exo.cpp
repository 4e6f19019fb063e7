#include "boards/sim/plant/exo.hpp"

#include "firmware/core/same_bits.hpp"

namespace exo::sim {

std::array<double, 2> Exo::gravity_nm() const {
  if (!same_bits(model_geom_, p.geom)) {  // a changed bit pattern only costs a rebuild
    model_ = control::ExoModel<double>(p.geom);
    model_geom_ = p.geom;
  }
  return model_.gravity(s.theta_rad[0], s.theta_rad[1]);
}

}  // namespace exo::sim
