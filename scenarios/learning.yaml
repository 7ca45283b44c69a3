# What learning buys: cmac_sd at Table II rates against much faster adaptation, and PD,
# with the uncertainty from t = 4 s.  Run: cosim run scenarios/learning.yaml
name: learning
description: "cmac_sd learning rates: Table II against 1e4 times faster, and PD, uncertainty from 4 s"
start_time: 0.0
stop_time: 10.0
step_size: 0.001        # s, communication step; the plant integrates with 4 RK4 substeps
algorithm: gauss_seidel
backend: auto           # FMUs where a C compiler exists, else in-process

components:
  reference:
    component: reference          # circle: centre (0.0635, 0.20) m, radius 0.02 m, 5 s a lap
  plant:
    component: fivebar            # uniform-rod reading of Table I (delta = 0)
  disturbance:
    component: disturbance        # L(x, t) = t_l + f_l as motor torques from t_on = 4 s
    parameters: {t_on: 4.0}
  controller:
    component: pd                 # replaced by each variant below

initial:                # start the plant at rest on the reference's first point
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
  - plant.q1 -> disturbance.q1
  - plant.q2 -> disturbance.q2
  - disturbance.tau_d1 -> plant.tau_d1
  - disturbance.tau_d2 -> plant.tau_d2

record:
  - reference.q1_ref
  - reference.q2_ref
  - reference.x_ref
  - reference.y_ref
  - plant.q1
  - plant.q2
  - plant.dq1
  - plant.dq2
  - plant.x
  - plant.y
  - controller.tau1
  - controller.tau2
  - disturbance.tau_d1
  - disturbance.tau_d2

variants:
  cmac_sd:
    label: CMAC-SD, Table II rates
    components: {controller: {component: cmac_sd}}
  cmac_sd_fast:
    label: CMAC-SD, beta x 1e4
    components: {controller: {component: cmac_sd, parameters: {beta_w: 2500.0, beta_m: 2500.0, beta_sigma: 2500.0}}}
  pd:
    label: PD
    components: {controller: {component: pd}}

metrics:
  joints:
    A: {position: plant.q1, reference: reference.q1_ref, torque: controller.tau1}
    B: {position: plant.q2, reference: reference.q2_ref, torque: controller.tau2}
  path: {x: plant.x, y: plant.y, x_ref: reference.x_ref, y_ref: reference.y_ref}
