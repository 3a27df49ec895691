# Under-ice robustness (thesis 11.5-11.6): the varying-ice scenario's bottom (auvsil.terrain
# family varying_ice, its committed seed 31) under regenerated undulating ice of random mean
# draft, amplitude and keel count, with a random current.
#   .venv/bin/python -m auvsil.sweep config/sweeps/ice_draft.yaml --workers 2
name: ice_draft
scenario: ../scenarios/varying_ice.yaml
runs: 16
seed: 31
workers: 2
runner: host
vary:
  seed: run_seed
  terrain.generator: {value: {family: varying_ice, seed: 31}}   # the scenario's bottom
  terrain.generator.ice_mean_draft_m: {uniform: [15.0, 40.0]}
  terrain.generator.ice_amplitude_m: {uniform: [2.0, 12.0]}
  terrain.generator.ice_keels: {randint: [0, 10]}
  current.north_mps: {normal: [0.0, 0.1], clip: [-0.3, 0.3]}
  current.east_mps: {normal: [0.0, 0.1], clip: [-0.3, 0.3]}
