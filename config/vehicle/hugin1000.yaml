# HUGIN-1000-class vehicle: a public stand-in for the confidential FFI/Kongsberg model
# of thesis chapter 3. Structure: thesis eqs. 3.2.1-3.2.22 (see plant/README.md).
# Sources, as named after each value:
#   [T2.1]   thesis table 2.1 public HUGIN 1000 figures
#   [REMUS]  REMUS 100 coefficient (Prestero 2001) scaled to L = 4.5 m by
#            lambda^(3+k), lambda = 4.5/1.33 = 3.383, k = the power of metres in the unit
#   [FIT]    fitted (tools/auvsil/fit_vehicle.py) to the thesis section 3.3 targets, held by
#            test/plant/test_thesis_model_tests.cpp:
#              test 1: surge 2.05 m/s, 95 % in ~50 s, roll ~1 deg;  test 2: r 0.095 rad/s,
#              v 0.25 m/s, u 1.85 m/s;  test 3: peak q 0.096 rad/s, w 0.3 m/s;
#              test 4: roll ~43 deg (fit gives ~36 deg settled, < 52 deg peak), pitch < 80 deg
#   [GEOM]   geometry estimate for a 4.5 m x 0.75 m hull with the origin at the CB
#   [ASSUME] engineering assumption, stated
# Signs: SNAME hydrodynamic derivatives (damping derivatives negative).
# Fin sign convention (eq. 3.2.20): a positive top/bottom fin angle pushes the tail to
# starboard (Y > 0) and turns the nose to port (N < 0, r < 0); a positive port/starboard
# fin angle pushes the tail down (Z > 0) and pitches the nose up (M > 0, q > 0).
name: hugin1000-public-standin

rigid_body:
  # Entrained water: all free-flooding water (1.3 m^3 x 1025 kg/m^3 - 650 kg dry = 682 kg)
  # moves with the hull, so it is rigid-body mass (M, C); it is weight and buoyancy at
  # once, so W = m g = rho g V = B (neutral, [T2.1]).
  mass_kg: 1332.5               # rho V, V = 1.3 m^3 [T2.1] (650 kg dry + 682 kg flooded)
  displaced_volume_m3: 1.3      # [T2.1] total volume incl. free-flooded space
  water_density_kgpm3: 1025.0   # sea water [ASSUME]
  gravity_mps2: 9.81
  cg_m: [0.0, 0.0, 0.0146]      # z_g: [FIT] (z_g W = 191 N m; sets the 1 deg roll of test 1 with Q,
                                # the pitch stiffness of test 3, the roll of test 4)
  cb_m: [0.0, 0.0, 0.0]         # BODY origin at the centre of buoyancy [GEOM]
  ixx_kgm2: 88.6                # REMUS Ixx 0.177 x (m/m_remus) x lambda^2 (same radii of gyration / L)
  iyy_kgm2: 1727.0              # REMUS Iyy 3.45 x (m/m_remus) x lambda^2
  izz_kgm2: 1727.0              # REMUS Izz 3.45 x (m/m_remus) x lambda^2

added_mass:                     # [REMUS] scaled, symmetric M_A (N_vdot = Y_rdot, M_wdot = Z_qdot)
  X_udot: -36.0                 # -0.930 kg x lambda^3
  Y_vdot: -1375.0               # -35.5 kg x lambda^3
  Z_wdot: -1375.0               # -35.5 kg x lambda^3
  K_pdot: -31.2                 # -0.0704 kg m^2 x lambda^5
  M_qdot: -2163.0               # -4.88 kg m^2 x lambda^5
  N_rdot: -2163.0               # -4.88 kg m^2 x lambda^5
  Y_rdot: 252.8                 # +1.93 kg m x lambda^4
  Z_qdot: -252.8                # -1.93 kg m x lambda^4

# Speed-proportional damping, the thesis's D(nu) (eq. 3.2.9; 5.1.6 names K_up, M_uq, N_ur).
# The Munk moments and added-mass cross terms come from C_A(nu_r) (eq. 3.2.7), so these are
# the lift/viscous parts only (REMUS combined coefficient minus its added-mass part, e.g.
# N_uv = -24.0 + 34.6 = +10.6 kg before scaling); the fit then moved them as noted.
# The hull is treated as a body of revolution: Z_uw = Y_uv, Z_uq = -Y_ur, M_uw = -N_uv.
damping:
  X_uabsu: -86.6                # [FIT] top speed with T_nn, speed loss in test 2 (REMUS x lambda^2: -18.5)
  Y_uv: -608.0                  # [FIT] drift v/u of test 2 (REMUS lift part x lambda^2: -327)
  Y_ur: 238.0                   # REMUS fin part (5.22 + 0.93) kg/rad x lambda^3
  Z_uw: -608.0                  # = Y_uv (symmetry) [FIT]; heave of test 3
  Z_uq: -238.0                  # = -Y_ur (symmetry)
  K_up: -1455.0                 # [FIT] roll damping: roll of test 4 (roll is heavily damped)
  M_uw: -1302.0                 # = -N_uv (symmetry) [FIT]
  M_uq: -1839.0                 # [FIT] peak pitch rate of test 3 (REMUS lift part x lambda^4: -515)
  N_uv: 1302.0                  # [FIT] directional stability against the Munk moment (REMUS: +409)
  N_ur: -1320.0                 # [FIT] yaw rate of test 2 (REMUS lift part x lambda^4: -515)

# Quadratic cross-flow drag so the model is valid from rest (thesis 3.3.1 notes the
# speed-proportional model is not). [REMUS] x lambda^(3+k), times a common factor 0.0269
# [FIT] (full REMUS values dominate the thesis's speed-proportional terms at 2 m/s and the
# turn and pitch rates could not be reached).
crossflow:
  Y_vabsv: -40.35               # -131 kg/m x lambda^2 x 0.0269
  Y_rabsr: 2.227                # +0.632 kg m/rad^2 x lambda^4 x 0.0269
  Z_wabsw: -40.35               # -131 kg/m x lambda^2 x 0.0269
  Z_qabsq: -2.227               # -0.632 x lambda^4 x 0.0269
  K_pabsp: -1.549               # -0.130 kg m^2/rad^2 x lambda^5 x 0.0269
  M_wabsw: 3.309                # +3.18 kg x lambda^3 x 0.0269
  M_qabsq: -2240.8              # -188 kg m^2/rad^2 x lambda^5 x 0.0269
  N_vabsv: -3.309               # -3.18 kg x lambda^3 x 0.0269
  N_rabsr: -1120.4              # -94.0 kg m^2/rad^2 x lambda^5 x 0.0269

# Propeller, quasi-steady (eqs. 3.2.15, 3.2.16). Nominal 2.65 rev/s gives 2.05 m/s (thesis 3.3.1).
propeller:
  T_nn: 51.82                   # [FIT] = -X_u|u| (2.05/2.65)^2: 2.05 m/s at 2.65 rev/s (test 1)
  T_nu: 0.0                     # [ASSUME] advance-ratio loss folded into X_u|u|
  Q_nn: 0.4743                  # [FIT] Q = z_g W sin(1 deg) at 2.65 rev/s: roll ~1 deg of test 1
  Q_nu: 0.0                     # [ASSUME]
  max_rps: 5.0                  # [ASSUME] command range 0..5 rev/s (about 4 m/s, above HUGIN's 5 kn)
  rate_limit_rps2: 0.0548       # [FIT] spin-up limit giving test 1's slow rise (95 % in ~50 s);
                                # a faster propeller with this drag would reach 95 % in ~15 s

# Fins (eqs. 3.2.19-3.2.21), one fin's coefficients; four fins: top, bottom, port, starboard.
fins:
  Y_du2: 59.3                   # [FIT] yaw rate of test 2 (REMUS 9.64/2 kg/m x lambda^2: 55.2)
  Z_du2: 106.0                  # [FIT] peak pitch rate of test 3 against gravity
  lx_m: 2.0                     # [GEOM] fin centre of pressure 2.0 m aft of the CB
  ly_m: 0.45                    # [GEOM] port/starboard fins' centre of pressure off the centre line
  lz_m: 0.45                    # [GEOM] top/bottom fins' centre of pressure above/below
  X_d2u2: 0.0                   # [FIT] fin drag: the fit drives it to 0 (test 2's speed loss comes
                                # from C(nu) and X_u|u|); kept in the model (eq. 3.2.21)
  max_deg: 12.5                 # saturation, thesis 3.3.2
  rate_limit_degps: 20.0        # [ASSUME] servo rate, typical electro-mechanical AUV fin actuator

hull:
  length_m: 4.5                 # [T2.1] (clearance capsule)
  diameter_m: 0.75              # [T2.1]

integrator:
  step_s: 0.005                 # fixed RK4 step (4 steps per 50 Hz tick)

current:                        # variation about the scenario's `current` (mean)
  time_constant_s: 0.0          # 0 = constant; > 0: first-order Gauss-Markov, seeded by scenario seed
  sigma_mps: 0.0                # stationary std of each horizontal component

node:
  stale_command_s: 0.5          # report ACTUATOR_CMD missing for longer than this
  clearance_max_distance_m: 200.0
  report_interval_s: 5.0        # least time between two stderr reports of one kind
