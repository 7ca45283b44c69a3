# A recorded reference replayed from a log instead of the reference component: the
# same circle, 2 s at 1 kHz, into cmac_sd and PD (tracks as with the component: see
# tests/components/table/test_replay.py). The log was made by running
# scenarios/nominal.yaml (variant cmac_sd, stop 2 s) recording the reference's outputs.
# Run: cosim run scenarios/replay.yaml   (results in results/replay/)
name: replay
description: "Nominal tracking with the reference replayed from scenarios/logs/reference_circle.csv"
start_time: 0.0
stop_time: 2.0
step_size: 0.001
algorithm: gauss_seidel
backend: auto

components:
  reference:
    component: table                # a log's columns as outputs (components/table)
    options:
      file: logs/reference_circle.csv   # relative to this file
      outside: error                # the run must stay within the recorded 0..2 s
  plant:
    component: fivebar
    inputs: {tau_d1: 0.0, tau_d2: 0.0}
  controller:
    component: pd

initial:
  - reference.q1_ref -> plant.q1_0
  - reference.q2_ref -> plant.q2_0

connections:
  - plant.q1 -> controller.q1
  - plant.q2 -> controller.q2
  - plant.dq1 -> controller.dq1
  - plant.dq2 -> controller.dq2
  - reference.q1_ref -> controller.q1_ref
  - reference.q2_ref -> controller.q2_ref
  - reference.dq1_ref -> controller.dq1_ref
  - reference.dq2_ref -> controller.dq2_ref
  - reference.ddq1_ref -> controller.ddq1_ref
  - reference.ddq2_ref -> controller.ddq2_ref
  - controller.tau1 -> plant.tau1
  - controller.tau2 -> plant.tau2

record: [reference.q1_ref, reference.q2_ref, plant.q1, plant.q2, plant.x, plant.y, controller.tau1, controller.tau2]

variants:
  cmac_sd:
    label: CMAC with signed distance
    components: {controller: {component: cmac_sd}}
  pd:
    label: PD
    components: {controller: {component: pd}}

metrics:
  e_A: {mean: reference.q1_ref - plant.q1, unit: mrad}
  mse_A: {mean_square: reference.q1_ref - plant.q1, unit: mrad^2}
  e_B: {mean: reference.q2_ref - plant.q2, unit: mrad}
  mse_B: {mean_square: reference.q2_ref - plant.q2, unit: mrad^2}
  max_abs_e_A: {max_abs: reference.q1_ref - plant.q1, unit: mrad, label: max |e_A|, group: more}
  max_abs_e_B: {max_abs: reference.q2_ref - plant.q2, unit: mrad, label: max |e_B|, group: more}

figures:
  errors:
    title: tracking error against the replayed reference
    panels:
      - {signals: [reference.q1_ref - plant.q1], ylabel: "A: e (rad)"}
      - {signals: [reference.q2_ref - plant.q2], ylabel: "B: e (rad)"}
