# The paper's closed-loop runs: the base scenario with each run's overrides (key.path=value, as
# with `efish run --set`; the run's name is set too). corner_avoidance: figs. 14-15, the robot
# heading toward the corner (x = 1, y = 0.75), the wall first on its right. fig16_*: fig. 16,
# five start poses in the empty tank and the same five with object A.
schema_version: 1
base: closed_loop.yaml
runs:
  - {name: corner_avoidance, set: ["robot.start.position_m=[0.0, -0.1]", "robot.start.heading_deg=30.0"]}
  - {name: fig16_empty_1, set: ["robot.start.position_m=[-0.5, 0.0]", "robot.start.heading_deg=0"]}
  - {name: fig16_empty_2, set: ["robot.start.position_m=[-0.5, 0.3]", "robot.start.heading_deg=-15"]}
  - {name: fig16_empty_3, set: ["robot.start.position_m=[-0.4, -0.4]", "robot.start.heading_deg=20"]}
  - {name: fig16_empty_4, set: ["robot.start.position_m=[0.0, 0.5]", "robot.start.heading_deg=-30"]}
  - {name: fig16_empty_5, set: ["robot.start.position_m=[-0.3, -0.2]", "robot.start.heading_deg=10"]}
  - name: fig16_object_1
    set: [&A "objects=[{name: A, shape: circle, center_m: [0.3, 0.0], radius_m: 0.08, material: insulating}]",
          "robot.start.position_m=[-0.5, 0.0]", "robot.start.heading_deg=0"]
  - {name: fig16_object_2, set: [*A, "robot.start.position_m=[-0.5, 0.3]", "robot.start.heading_deg=-15"]}
  - {name: fig16_object_3, set: [*A, "robot.start.position_m=[-0.4, -0.4]", "robot.start.heading_deg=20"]}
  - {name: fig16_object_4, set: [*A, "robot.start.position_m=[0.0, 0.5]", "robot.start.heading_deg=-30"]}
  - {name: fig16_object_5, set: [*A, "robot.start.position_m=[-0.3, -0.2]", "robot.start.heading_deg=10"]}
