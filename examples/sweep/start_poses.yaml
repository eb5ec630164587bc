# Random start poses of the default scenario (a small survival study, docs/sweep.md): 16 samples
# of the start position and heading, 20 s each; the rows keep the nose's path.
sweep_version: 1
base: ../../scenarios/default.yaml
set: ["simulation.duration_s=20"]
keep_path: true
random:
  samples: 16
  seed: 2011
  uniform:
    robot.start.position_m: [[-0.55, -0.45], [0.6, 0.45]]
    robot.start.heading_deg: [-180, 180]
