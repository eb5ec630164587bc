# A two-key grid over the default scenario: the CPG's frequency and the object's position, 10 s
# of closed-loop swimming each (docs/sweep.md). Run it with
#   build/bin/efish sweep examples/sweep/gait.yaml --out out/sweep
# or over MPI ranks:
#   mpirun -n 2 build/bin/efish sweep examples/sweep/gait.yaml --out out/sweep
sweep_version: 1
base: ../../scenarios/default.yaml
set: ["simulation.duration_s=10"]
grid:
  robot.gait.frequency_hz: [0.6, 0.8, 1.0, 1.2]
  objects[0].center_m: [[0.3, -0.2], [0.5, -0.2]]
