# Robustness of the CAS in the demo terrain against start pose and ocean current.
#   .venv/bin/python -m auvsil.sweep config/sweeps/rugged_start_current.yaml --workers 2
# Each run: tools/sil.sh run SCENARIO --out DIR --host (single-process lockstep host).
name: rugged_start_current
scenario: ../scenarios/rugged_terrain.yaml
runs: 20
seed: 2007
workers: 2
runner: host
vary:
  seed: run_seed                                   # sensor noise etc. differ per run
  start.north_m: {normal: [0.0, 10.0]}
  start.east_m: {normal: [0.0, 10.0]}
  start.heading_deg: {uniform: [-20.0, 20.0]}
  current.north_mps: {normal: [0.0, 0.15], clip: [-0.5, 0.5]}
  current.east_mps: {normal: [0.0, 0.15], clip: [-0.5, 0.5]}
