# Thesis assignment item 5: vary the distribution of obstacles. Every run flies the demo
# scenario's waypoints over a generated flat bottom (auvsil.terrain, family flat) with
# 2..6 random obstacles of random shape, position and size on and beside the route.
#   .venv/bin/python -m auvsil.sweep config/sweeps/obstacles.yaml --workers 2
name: obstacles
scenario: ../scenarios/rugged_terrain.yaml
runs: 24
seed: 5
workers: 2
runner: host
vary:
  seed: run_seed
  terrain.generator: {value: {family: flat, base_depth_m: 110.0}}
  terrain.generator.obstacles:
    list:
      count: [2, 6]
      item:
        north_m: {uniform: [100.0, 700.0]}
        east_m: {normal: [0.0, 40.0]}
        radius_m: {uniform: [15.0, 60.0]}
        height_m: {uniform: [20.0, 90.0]}
        shape: {choice: [mesa, cone, cylinder]}
  start.depth_m: 90.0                              # 20 m over the flat bottom
  start.heading_deg: {uniform: [-10.0, 10.0]}
