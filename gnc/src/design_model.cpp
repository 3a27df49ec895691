#include "auvsil/gnc/design_model.hpp"

#include <cmath>

#include "auvsil/gnc/types.hpp"

namespace auvsil::gnc {

VehicleDesignData design_data_from_vehicle(const vehicle::VehicleParams& p, double u0_mps) {
  const vehicle::LinearisedRotation lin = vehicle::linearise_rotation(p, u0_mps);
  VehicleDesignData d;
  auto& a = d.params;
  a.u0_mps = u0_mps;
  a.roll_inertia_kgm2 = lin.mass(0, 0);
  a.pitch_inertia_kgm2 = lin.mass(1, 1);
  a.yaw_inertia_kgm2 = lin.mass(2, 2);
  a.roll_damping_nms = lin.damping(0, 0);
  a.pitch_damping_nms = lin.damping(1, 1);
  a.yaw_damping_nms = lin.damping(2, 2);
  a.zg_w_nm = lin.zg_w_nm;
  a.mass_kg = p.mass_kg;
  a.zg_m = p.r_g_m.z() - p.r_b_m.z();
  a.fin_moment_per_rad_u2 = lin.fin_torque_per_rad / (u0_mps * u0_mps);
  a.prop_q_nn = p.Q_nn;
  a.prop_q_nu = p.Q_nu;
  a.fin_max_rad = p.fin_max_rad;
  a.fin_rate_max_radps = p.fin_rate_limit_radps;
  a.validate();
  d.propeller_rps_per_mps = lin.propeller_rps > 0.0
                                ? lin.propeller_rps / u0_mps
                                : vehicle::propeller_rps_for_speed(p, u0_mps) / u0_mps;
  return d;
}

}  // namespace auvsil::gnc

#include "auvsil/math/rotation.hpp"
#include "auvsil/vehicle/model.hpp"

namespace auvsil::gnc {

double design_roll_rest(const vehicle::VehicleParams& p, const NavState& s, double vdot_mps2) {
  vehicle::Vector6d nu;
  nu << s.u_mps, s.v_mps, s.w_mps, s.p_radps, s.q_radps, s.r_radps;
  const vehicle::Matrix6d M = p.mass_matrix();
  const vehicle::Vector6d c = vehicle::coriolis_force(M, nu);
  const vehicle::Vector6d d = vehicle::damping_force(p, nu);
  const vehicle::Vector6d g =
      vehicle::restoring_force(p, math::rotation_body_to_ned(s.roll_rad, s.pitch_rad, s.yaw_rad));
  const vehicle::Vector6d prop = vehicle::propeller_force(p, s.propeller_rps, s.u_mps);
  return M(3, 1) * vdot_mps2 + c(3) + d(3) + g(3) - prop(3);
}

}  // namespace auvsil::gnc
