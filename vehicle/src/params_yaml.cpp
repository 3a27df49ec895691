#include "auvsil/vehicle/params_yaml.hpp"

#include <cmath>
#include <numbers>

#include <Eigen/LU>

namespace auvsil::vehicle {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kBig = 1e7;

// A hydrodynamic derivative with a required sign: sign < 0 -> [-kBig, 0], > 0 -> [0, kBig].
double deriv(const config::Node& n, const std::string& key, int sign) {
  if (sign < 0) return n.number(key, -kBig, 0.0);
  if (sign > 0) return n.number(key, 0.0, kBig);
  return n.number(key, -kBig, kBig);
}
// A file with a scenario's override block (same layout) merged over it.
config::Node load_with_overrides(const std::string& path, const YAML::Node& overrides,
                                 const char* block) {
  config::Node file = config::Node::load_file(path);
  if (!overrides.IsDefined() || overrides.IsNull()) return file;
  if (!overrides.IsMap())
    throw config::ConfigError(path + ": the " + block + " override block must be a map");
  return config::Node(config::merge_yaml(file.yaml(), overrides), path);
}
}  // namespace

VehicleParams load_vehicle(const std::string& path, const YAML::Node& overrides) {
  return parse_vehicle(load_with_overrides(path, overrides, "plant"));
}

VehicleParams parse_vehicle(const config::Node& root) {
  root.only_keys({"name", "rigid_body", "added_mass", "damping", "crossflow", "propeller", "fins",
                  "hull", "integrator", "current", "node"});
  VehicleParams p;
  p.file = root.file();

  const auto rb = root.child("rigid_body");
  rb.only_keys({"mass_kg", "displaced_volume_m3", "water_density_kgpm3", "gravity_mps2", "cg_m",
                "cb_m", "ixx_kgm2", "iyy_kgm2", "izz_kgm2", "ixy_kgm2", "ixz_kgm2", "iyz_kgm2"});
  p.mass_kg = rb.number("mass_kg", 1.0, 1e6);
  p.water_density_kgpm3 = rb.number("water_density_kgpm3", 990.0, 1060.0);
  p.gravity_mps2 = rb.number("gravity_mps2", 9.7, 9.9);
  const double volume = rb.number("displaced_volume_m3", 1e-3, 1e3);
  p.weight_n = p.mass_kg * p.gravity_mps2;
  p.buoyancy_n = p.water_density_kgpm3 * p.gravity_mps2 * volume;
  if (std::abs(p.buoyancy_n - p.weight_n) > 0.2 * p.weight_n) {
    throw config::ConfigError(rb.where("displaced_volume_m3") +
                              ": buoyancy differs from weight by more than 20 % (allowed range "
                              "0.8 to 1.2 W)");
  }
  const auto cg = rb.numbers("cg_m", 3, -2.0, 2.0);
  const auto cb = rb.numbers("cb_m", 3, -2.0, 2.0);
  p.r_g_m = {cg[0], cg[1], cg[2]};
  p.r_b_m = {cb[0], cb[1], cb[2]};
  const double ixx = rb.number("ixx_kgm2", 1e-3, 1e7), iyy = rb.number("iyy_kgm2", 1e-3, 1e7),
               izz = rb.number("izz_kgm2", 1e-3, 1e7);
  const double ixy = rb.number_or("ixy_kgm2", 0.0, -1e6, 1e6),
               ixz = rb.number_or("ixz_kgm2", 0.0, -1e6, 1e6),
               iyz = rb.number_or("iyz_kgm2", 0.0, -1e6, 1e6);
  p.inertia_kgm2 << ixx, -ixy, -ixz, -ixy, iyy, -iyz, -ixz, -iyz, izz;

  const auto am = root.child("added_mass");
  am.only_keys({"X_udot", "Y_vdot", "Z_wdot", "K_pdot", "M_qdot", "N_rdot", "Y_rdot", "Z_qdot"});
  p.X_udot = deriv(am, "X_udot", -1);
  p.Y_vdot = deriv(am, "Y_vdot", -1);
  p.Z_wdot = deriv(am, "Z_wdot", -1);
  p.K_pdot = deriv(am, "K_pdot", -1);
  p.M_qdot = deriv(am, "M_qdot", -1);
  p.N_rdot = deriv(am, "N_rdot", -1);
  p.Y_rdot = deriv(am, "Y_rdot", 0);
  p.Z_qdot = deriv(am, "Z_qdot", 0);

  const auto d = root.child("damping");
  d.only_keys({"X_uabsu", "Y_uv", "Y_ur", "Z_uw", "Z_uq", "K_up", "M_uw", "M_uq", "N_uv", "N_ur"});
  p.X_uabsu = deriv(d, "X_uabsu", -1);
  p.Y_uv = deriv(d, "Y_uv", -1);
  p.Y_ur = deriv(d, "Y_ur", 0);
  p.Z_uw = deriv(d, "Z_uw", -1);
  p.Z_uq = deriv(d, "Z_uq", 0);
  p.K_up = deriv(d, "K_up", -1);
  p.M_uw = deriv(d, "M_uw", 0);
  p.M_uq = deriv(d, "M_uq", -1);
  p.N_uv = deriv(d, "N_uv", 0);
  p.N_ur = deriv(d, "N_ur", -1);

  const auto cf = root.child("crossflow");
  cf.only_keys({"Y_vabsv", "Y_rabsr", "Z_wabsw", "Z_qabsq", "K_pabsp", "M_wabsw", "M_qabsq",
                "N_vabsv", "N_rabsr"});
  p.Y_vabsv = deriv(cf, "Y_vabsv", -1);
  p.Y_rabsr = deriv(cf, "Y_rabsr", 0);
  p.Z_wabsw = deriv(cf, "Z_wabsw", -1);
  p.Z_qabsq = deriv(cf, "Z_qabsq", 0);
  p.K_pabsp = deriv(cf, "K_pabsp", -1);
  p.M_wabsw = deriv(cf, "M_wabsw", 0);
  p.M_qabsq = deriv(cf, "M_qabsq", -1);
  p.N_vabsv = deriv(cf, "N_vabsv", 0);
  p.N_rabsr = deriv(cf, "N_rabsr", -1);

  const auto pr = root.child("propeller");
  pr.only_keys({"T_nn", "T_nu", "Q_nn", "Q_nu", "max_rps", "rate_limit_rps2"});
  p.T_nn = pr.number("T_nn", 1e-6, kBig);
  p.T_nu = pr.number("T_nu", 0.0, kBig);
  p.Q_nn = pr.number("Q_nn", -kBig, kBig);
  p.Q_nu = pr.number("Q_nu", -kBig, kBig);
  p.propeller_max_rps = pr.number("max_rps", 0.1, 100.0);
  p.propeller_rate_limit_rps2 = pr.number("rate_limit_rps2", 1e-3, 1e3);

  const auto f = root.child("fins");
  f.only_keys({"Y_du2", "Z_du2", "lx_m", "ly_m", "lz_m", "X_d2u2", "max_deg", "rate_limit_degps"});
  p.Y_du2 = f.number("Y_du2", -kBig, kBig);
  p.Z_du2 = f.number("Z_du2", -kBig, kBig);
  p.fin_lx_m = f.number("lx_m", 0.0, 10.0);
  p.fin_ly_m = f.number("ly_m", 0.0, 5.0);
  p.fin_lz_m = f.number("lz_m", 0.0, 5.0);
  p.X_d2u2 = deriv(f, "X_d2u2", -1);
  p.fin_max_rad = f.number("max_deg", 0.1, 45.0) * kDeg;
  p.fin_rate_limit_radps = f.number("rate_limit_degps", 0.1, 1000.0) * kDeg;

  const auto h = root.child("hull");
  h.only_keys({"length_m", "diameter_m"});
  p.hull_length_m = h.number("length_m", 0.1, 50.0);
  p.hull_diameter_m = h.number("diameter_m", 0.01, 5.0);
  if (p.hull_diameter_m >= p.hull_length_m) {
    throw config::ConfigError(h.where("diameter_m") + ": must be less than hull.length_m");
  }

  const auto in = root.child("integrator");
  in.only_keys({"step_s"});
  p.step_s = in.number("step_s", 1e-4, 0.02);

  if (auto c = root.maybe_child("current")) {
    c->only_keys({"time_constant_s", "sigma_mps"});
    p.current_time_constant_s = c->number_or("time_constant_s", 0.0, 0.0, 1e6);
    p.current_sigma_mps = c->number_or("sigma_mps", 0.0, 0.0, 5.0);
  }
  return p;
}

DesignModel load_design_model(const std::string& path, const YAML::Node& overrides) {
  const config::Node file = load_with_overrides(path, overrides, "design_model");
  DesignModel d;
  const auto point = file.child("design_point");
  point.only_keys({"surge_speed_mps"});
  d.u0_mps = point.number("surge_speed_mps", 0.5, 5.0);
  // The rest is a vehicle file without the plant's own sections.
  YAML::Node vehicle = YAML::Clone(file.yaml());
  vehicle.remove("design_point");
  for (const char* plant_only : {"current", "node"}) {
    if (vehicle[plant_only])
      throw config::ConfigError(file.where(plant_only) +
                                ": the plant's own section, not part of a design model");
  }
  d.params = parse_vehicle(config::Node(vehicle, file.file()));
  return d;
}

std::string design_model_path(const std::string& config_dir) {
  return config_dir + "/gnc/design_model.yaml";
}

}  // namespace auvsil::vehicle
