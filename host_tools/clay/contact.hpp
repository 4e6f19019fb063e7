// The point of the clay surface under the finger (dissertation section 5.3.3).
//
// The clay's top face is the boundary surface of the volume at one parameter direction's end
// (e.g. v = v_max). The finger's lateral position (two world axes, e.g. x and z) selects the
// surface point; its height along the up axis is what is streamed. Searching a volume's face needs
// the face as a surface; nodal mapping (Sederberg & Parry's "known parameter values") avoids a
// global search: a grid of nodes with known face parameters is kept with their current positions,
// the finger's lateral position is located in the node grid, and the parameters are interpolated
// linearly over the containing node triangle (a first-order approximation). A few Newton steps on
// the 2x2 lateral system S_lat(a, b) = finger_lat then make it exact; the normal is
// S_a x S_b, turned outward.
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "host_tools/clay/nurbs_volume.hpp"

namespace clay {

struct FaceSpec {
  int face_dir = 1;          // parameter direction fixed on the face
  bool at_max = true;        // the face at the upper end of that direction
  int up_axis = 1;           // world axis of the streamed coordinate (height)
  std::array<int, 2> lateral_axes{0, 2};  // world axes the finger's lateral position is given in
};

struct ContactResult {
  bool found = false;        // the lateral position lies over the face and Newton converged
  Eigen::Vector3d uvw{0, 0, 0};
  Eigen::Vector3d point{0, 0, 0};   // on the surface, m
  Eigen::Vector3d normal{0, 1, 0};  // unit, outward
  Eigen::Vector2d initial_ab{0, 0}; // the nodal-mapping estimate of the face parameters
  int newton_iters = 0;
  double lateral_error_m = 0.0;     // |S_lat - finger_lat| after the search
};

class SurfaceContact {
 public:
  // nodes_per_dir >= 2 nodes along each face parameter, uniformly spaced in parameter.
  SurfaceContact(const NurbsVolume& vol, FaceSpec face = {}, int nodes_per_dir = 17);

  // Re-evaluates the node positions (after the volume deformed).
  void refresh(const NurbsVolume& vol);

  // The surface point whose lateral coordinates equal (lat0, lat1).
  ContactResult find(const NurbsVolume& vol, double lat0_m, double lat1_m, int max_newton = 6,
                     double tol_m = 1e-10) const;

  // Face parameters (a, b) -> volume parameters.
  Eigen::Vector3d uvw_of(const NurbsVolume& vol, double a, double b) const;
  const FaceSpec& face() const { return face_; }

 private:
  bool nodal_estimate(double x, double y, Eigen::Vector2d& ab) const;

  FaceSpec face_;
  std::array<int, 2> dirs_;  // the face's two free parameter directions
  int nodes_;
  std::vector<double> a_, b_;              // node parameters
  std::vector<Eigen::Vector2d> lat_;       // node lateral positions, row-major [ia * nodes + ib]
};

}  // namespace clay
