# A real chart: the continental slope off south-west Vancouver Island, from the topography
# and bathymetry sample that matplotlib ships (config/charts/README.md has its provenance),
# imported with
#   .venv/bin/python -m auvsil.terrain import config/charts/salish_topobathy.tif \
#       --origin 48.2389,-125.7833 --crop=-3000,3000,-1500,4500 --cell-m 50 \
#       --name salish_strait_bottom --out config/scenarios/terrain
# (sidecar: terrain/salish_strait_bottom.json). The mission is in latitude and longitude:
# 1.1 km up the slope from 441 m to 313 m of water, 20 m over the bottom, the CAS on. tools/sil.sh
# resolves it to metres in the run folder (docs/charts.md).
name: salish_chart
origin: {lat_deg: 48.2389, lon_deg: -125.7833}
terrain:
  bottom: terrain/salish_strait_bottom.asc
start: {lat_deg: 48.232602, lon_deg: -125.757724, depth_m: 420.0, heading_deg: -52.1,
        speed_mps: 2.0}
waypoints:
  - {lat_deg: 48.238899, lon_deg: -125.769837, altitude_m: 20.0}
cas:
  enabled: true
  critical_distance_m: 10.0
max_time_s: 800
seed: 1
