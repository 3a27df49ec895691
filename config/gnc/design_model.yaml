# gnc's design model of the vehicle: the 6-DOF model (thesis ch. 3, same structure and keys as
# the plant's config/vehicle/hugin1000.yaml, less its `current` and `node` sections) on which
# the autopilots (thesis 5.1-5.5), the feedback-linearising roll model (5.5), the bottom
# follower and depth controller (7.1, 10.3) and the CAS's edge-follower heading loop (10.3.1)
# are designed. The plant never reads this file and gnc and cas never read the plant's: the
# two may differ, as a real controller's model differs from the vehicle. The values start as
# the plant's nominal ones (sources and fit as given there); a scenario's `design_model:`
# block overrides keys here (same layout), its `plant:` block the truth, so a model mismatch
# is one scenario away (docs/design.md, "Design model").
design_point:
  surge_speed_mps: 2.0474       # u0 of the linearisation (thesis 5.1)

name: hugin1000-design-model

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

