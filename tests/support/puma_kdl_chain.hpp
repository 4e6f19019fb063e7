// The PUMA 560 as an orocos KDL chain, built from firmware/control/puma_params.hpp: the
// independent implementation the full RNE is checked and timed against (test-only dependency).
#pragma once
#include <kdl/chain.hpp>

#include "firmware/control/puma_params.hpp"

namespace exo::test {

// Modified DH: T(i-1,i) = [Rx(alpha) Tx(a) Tz(d)] Rz(theta). A fixed segment carries the bracket,
// the joint segment carries the link's inertia in link frame i (KDL's segment tip frame).
// payload: link 6 carries the exoskeleton (puma::kLoadedArm), as the rig's RNE does by default.
inline KDL::Chain make_puma_kdl_chain(bool payload = true) {
  namespace puma = exo::control::puma;
  const puma::ArmInertials& arm = payload ? puma::kLoadedArm : puma::kBareArm;
  KDL::Chain chain;
  for (int i = 0; i < puma::kDof; ++i) {
    const auto& row = puma::kDh[static_cast<unsigned>(i)];
    const KDL::Frame fixed = KDL::Frame(KDL::Rotation::RotX(row.alpha_rad)) * KDL::Frame(KDL::Vector(row.a_m, 0, 0)) *
                             KDL::Frame(KDL::Vector(0, 0, row.d_m));
    chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), fixed));
    const auto& c = arm.com_m[static_cast<unsigned>(i)];
    const auto& in = arm.inertia_kgm2[static_cast<unsigned>(i)];
    const KDL::RigidBodyInertia I(arm.mass_kg[static_cast<unsigned>(i)], KDL::Vector(c[0], c[1], c[2]),
                                  KDL::RotationalInertia(in[0], in[1], in[2], 0, 0, 0));
    chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ), KDL::Frame::Identity(), I));
  }
  return chain;
}

}  // namespace exo::test
