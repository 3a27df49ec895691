# Sonar emulator (auvsil_sonar): thesis section 4.1 and table 4.1.
# Body frame: x forward, y starboard, z down, origin at the hull's centre [m].
# Angles in *_deg keys (converted to radians at load). A scenario's `sonar`
# block overrides any of these keys.
max_range_m: 50.0                 # [m] every sonar (table 4.1)

vertical_altimeter:               # single beam straight down
  position_body_m: [0.5, 0.0, 0.375]
  depression_deg: 90.0            # below the body x-y plane
  azimuth_deg: 0.0                # from body x towards starboard

forward_altimeter:                # single beam forward and down
  position_body_m: [1.5, 0.0, 0.30]
  depression_deg: 45.0
  azimuth_deg: 0.0

side_scan:                        # port and starboard, perpendicular to the heading
  min_from_nadir_deg: 10.0        # sector 10..80 deg from vertical down
  max_from_nadir_deg: 80.0
  lines: 10                       # >= 10, evenly spaced, both ends included; shortest range returned
  port: {position_body_m: [0.0, -0.375, 0.0]}
  starboard: {position_body_m: [0.0, 0.375, 0.0]}

fls:                              # forward-looking sonar: 45 beams of 1 x 15 deg over 45 deg
  configuration: vertical         # vertical (fan in body x-z) | horizontal (fan in body x-y)
  position_body_m: [2.2, 0.0, 0.1]
  fov_deg: 45.0
  beam_across_deg: 15.0
  lines_per_beam: 3               # >= 3 lines across each beam; shortest range per beam
  tilt_deg: 0.0                   # depression of the fan centre
  azimuth_deg: 0.0

# Seeded sensor model (docs/faults.md), on by default with typical figures for sonars of
# this class (the `realistic` profile); a scenario's `sensor_profile: ideal` is the thesis's
# noise-free sonar, and `mild`/`fls` are presets of the noise campaign. Range resolution of
# such sonars is millimetres to centimetres (Tritech PA500 altimeter 1 mm, Teledyne BlueView
# M900-130 FLS 1.3 cm), so the error is what resolution leaves out: the footprint of a
# 6-15 deg beam on a rough or sloping bottom (0.05 m) and the sound-speed error (3 m/s in
# 1500 m/s: 0.2 % of range); 1 % of returns lost at random, all beyond 80 deg incidence,
# 0.2 % ghosts (fish, bubbles, multipath). The scenario's seed draws the noise.
noise:
  enabled: true
  range_sigma_m: 0.05             # [m] constant part of the standard deviation
  range_sigma_fraction: 0.002     # [-] part proportional to range
  dropout_probability: 0.01       # [-] per return (STATUS_INVALID)
  grazing_dropout_deg: 80.0       # echoes met more than this from the surface normal are lost (0 = off)
  spurious_probability: 0.002     # [-] per return: a spurious echo (ghost) instead
  spurious_min_range_m: 1.0       # [m] ghosts lie uniformly from here to max range
  seed: 1

image:                            # FLS_IMAGE fan picture (5 Hz)
  enabled: true
  range_bins: 256
  lines_per_beam: 9               # across-beam samples of the echo model
  min_range_m: 1.0
  width_px: 360
  height_px: 440
  backscatter_db: -27.0           # Lambert 10 log10(mu)
  spreading_db_per_decade: 40.0   # two-way spreading loss
  tvg_db_per_decade: 30.0         # time-varying gain
  absorption_db_per_m: 0.1        # compensated by the TVG
  pattern_sigma_fraction: 0.4     # Gaussian across-beam pattern, sigma / beam width
  pulse_length_m: 0.3
  noise_floor_db: -70.0
  display_min_db: -75.0
  display_max_db: -25.0
  speckle: true
  colormap: copper                # copper | bone | hot | jet | viridis | gray
  png_compression: 1              # ISA-L deflate level 0-3 (1: fast, zlib-1 size)
  message: polar                  # polar: FLS_IMAGE carries the echo levels (png-polar), viewers draw the fan; picture: the fan itself (png)
  seed: 1

# How the terrain grids are read (interpolation, what lies beyond them) is the scenario's
# terrain block, the one world the plant, the sonar and the navigation sensors all see.
