// Truth clearance and collision: the least distance from the hull, a capsule
// (length x diameter along body x, centred on the BODY origin), to the bottom and to the
// ice underside, its least depth below the sea surface, and whether it touches either
// or breaks the surface. Uses the world model (auvsil/world/world.hpp): the distance to
// the capsule is the distance to its axis segment minus its radius; the segment distance is
// found to within 1 cm by halving the intervals that a rigorous lower bound cannot rule out.
#pragma once

#include <memory>
#include <optional>

#include <Eigen/Core>

#include "auvsil/world/world.hpp"

namespace auvsil::plant {

enum class Contact : int8_t { kNone = 0, kBottom = 1, kIce = 2, kSurface = 3 };  // = clearance_t

struct Clearance {
  double bottom_m = 0.0;    // hull surface to bottom (max_distance_m when farther)
  double ice_m = 0.0;       // hull surface to ice underside (max_distance_m when none/farther)
  double surface_m = 0.0;   // least depth of the hull below the sea surface
  double min_m = 0.0;       // least of the three
  double altitude_m = 0.0;  // vertical: bottom depth below the origin minus origin depth
  double max_distance_m = 0.0;
  Contact contact = Contact::kNone;  // bottom, then ice, then surface when several
};

// The least clearance over a publishing window: the truth is computed every 50 Hz tick and
// published at 10 Hz, so each message carries the window's minima (per component), the
// latest altitude, and the first contact, so that no minimum between samples is missed.
class ClearanceWindow {
 public:
  void add(const Clearance& c);
  bool empty() const { return n_ == 0; }
  // The window's summary; starts a new window.
  Clearance take();

 private:
  Clearance acc_;
  int n_ = 0;
};

struct HullGeometry {
  double length_m = 4.5;
  double diameter_m = 0.75;
};

class ClearanceModel {
 public:
  // bottom: the sea floor grid; ice: optional ice-underside grid.
  ClearanceModel(const world::AscGrid& bottom, const std::optional<world::AscGrid>& ice,
                 const world::WorldOptions& options, HullGeometry hull, double max_distance_m);
  // Flat bottom and optional level ice (tests, scenarios without terrain files).
  static ClearanceModel flat(double bottom_depth_m, std::optional<double> ice_depth_m,
                             HullGeometry hull, double max_distance_m);

  // pos: BODY origin in NED; R_nb: body -> NED rotation.
  Clearance query(const Eigen::Vector3d& pos_ned_m, const Eigen::Matrix3d& R_nb) const;

  const world::World& bottom_world() const { return *bottom_; }
  const HullGeometry& hull() const { return hull_; }

 private:
  ClearanceModel() = default;
  double axis_distance(const world::World& w, const Eigen::Vector3d& a,
                       const Eigen::Vector3d& b) const;
  std::shared_ptr<const world::World> bottom_;  // bottom only
  std::shared_ptr<const world::World> ice_;     // the ice underside mirrored in z (none: no ice)
  HullGeometry hull_;
  double max_distance_m_ = 200.0;
};

}  // namespace auvsil::plant
