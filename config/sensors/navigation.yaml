# Navigation sensors (auvsil_navsensors, docs/navigation.md): what the sensors' datasheets
# give for their class. The emulator draws each run's errors from these figures (seeded by
# the scenario's seed); the aided inertial navigation in gnc (navigation: ains) is tuned from
# the same figures, as an engineer tunes a filter from the datasheets. A scenario's
# `nav_sensors:` block overrides keys here for the emulator only (a sensor worse than its
# datasheet, which the filter does not know). Body frame: x forward, y starboard, z down,
# origin at the hull's centre (the point STATE_TRUTH and STATE_EST describe) [m]; the IMU
# and the depth sensor sit there.
# Biases and scale errors given as "sigma" are drawn once per run from a normal
# distribution; a datasheet's +- bound is read as 2 sigma.

imu:                      # navigation-grade ring-laser-gyro IMU, Honeywell HG9900 class
  gyro:
    angle_random_walk_deg_per_sqrt_h: 0.002      # HG9900 class: ARW < 0.002 deg/sqrt(h)
    bias_sigma_deg_per_h: 0.003                  # bias stability < 0.003 deg/h (turn-on bias)
    bias_random_walk_deg_per_h_per_sqrt_h: 0.003 # in-run drift of the same order per sqrt(h)
    scale_error_sigma_ppm: 5.0                   # scale factor stability 5 ppm
  accel:
    velocity_random_walk_mps_per_sqrt_h: 0.0118  # 20 ug/sqrt(Hz), quartz pendulous accelerometer class
    bias_sigma_ug: 25.0                          # bias stability < 25 ug
    bias_random_walk_ug_per_sqrt_h: 10.0
    scale_error_sigma_ppm: 100.0                 # scale factor stability 100 ppm

dvl:                      # 600 kHz phased/piston 4-beam Janus DVL, Teledyne RDI Workhorse Navigator class
  position_body_m: [-1.0, 0.0, 0.3]
  beam_angle_deg: 30.0                # Janus beams 30 deg from vertical, 90 deg apart in azimuth
  min_altitude_m: 0.7                 # bottom track range 0.7-90 m at 600 kHz
  max_altitude_m: 90.0
  noise_sigma_mps: 0.005              # single-ping velocity noise per body axis at ~2 m/s
  scale_error_sigma: 0.001            # long-term accuracy +-0.2 % of speed (2 sigma)
  max_incidence_deg: 60.0             # a beam meeting the bottom beyond this from its normal is lost (steep slopes)
  max_rate_degps: 20.0                # pings lost while the angular rate exceeds this (manoeuvres)
  ping_loss_probability: 0.01         # random lost pings (fish, bubbles, aeration)
  water_track_noise_sigma_mps: 0.02   # water track (a layer a few metres out), single ping per body axis: assumed 4x the
                                      #   bottom track's (moving scatterers; datasheets give only long-term accuracy)

depth:                    # Paroscientific Digiquartz class pressure sensor, 1000 m full scale
  noise_sigma_m: 0.01                 # resolution 1e-8 FS; the rest is flow noise on the port
  bias_sigma_m: 0.05                  # accuracy 0.01 % of full scale (0.1 m, 2 sigma)

attitude:                 # fibre-optic gyrocompass / attitude sensor, iXblue Octans class
  roll_pitch_noise_sigma_deg: 0.01    # roll and pitch 0.01 deg RMS
  heading_noise_sigma_deg: 0.05       # heading 0.1 deg secant latitude RMS, split into
  heading_bias_sigma_deg: 0.05        #   white noise and a bias constant over the run
