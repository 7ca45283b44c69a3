# Table IV with every controller tuned fairly (cosim tune on the nominal case); the tuned
# values are in tuned/VARIANT.yaml. Run: cosim run scenarios/tuned.yaml
name: tuned
description: "Table IV, every controller tuned by cosim tune on the nominal case"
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
    label: CMAC with signed distance
    components: {controller: {component: cmac_sd}}
    parameter_files: [tuned/cmac_sd.yaml]
  cmac_smc:
    label: CMAC with SMC
    components: {controller: {component: cmac_smc}}
    parameter_files: [tuned/cmac_smc.yaml]
  rbf:
    label: RBF
    components: {controller: {component: rbf}}
    parameter_files: [tuned/rbf.yaml]
  pd:
    label: PD
    components: {controller: {component: pd}}
    parameter_files: [tuned/pd.yaml]

# cosim tune scenarios/tuned.yaml: every controller by the same procedure, objective, bounds
# policy (a decade either way of its default for gains, four for learning rates, log
# scale) and budget, on the nominal case
# (the disturbance never switched on). The torque limit is not a constraint here: each
# controller saturates at tau_max itself, so max |tau| <= 1 N.m holds by construction.
tune:
  objective: {mse_A: 1.0e6, mse_B: 1.0e6, chattering_A: 1.0e-3, chattering_B: 1.0e-3}  # mrad^2 + 1e-3 N.m/s
  cases:
    nominal: {disturbance.t_on: 1.0e9}
  evaluations: 60
  starts: 2
  seed: 1
  parameters:
    cmac_sd:
      controller.zeta1: {relative: 10, log: true}
      controller.zeta2: {relative: 10, log: true}
      controller.lambda: {relative: 10, log: true}
      controller.beta_w: {relative: 1.0e4, log: true}     # learning rates: four decades
      controller.beta_m: {relative: 1.0e4, log: true}
      controller.beta_sigma: {relative: 1.0e4, log: true}
    cmac_smc:
      controller.K: {relative: 10, log: true}
      controller.lambda: {relative: 10, log: true}
    rbf:
      controller.gamma: {relative: 1.0e4, log: true}      # learning rate: four decades
      controller.Kv: {relative: 10, log: true}
      controller.lambda: {relative: 10, log: true}
    pd:
      controller.Kp: {relative: 10, log: true}
      controller.Kd: {relative: 10, log: true}

metrics:
  # Tables III and IV: e = q_ref - q per joint (eq. 12), mean and mean square
  e_A: {mean: reference.q1_ref - plant.q1, unit: mrad}
  mse_A: {mean_square: reference.q1_ref - plant.q1, unit: mrad^2}
  e_B: {mean: reference.q2_ref - plant.q2, unit: mrad}
  mse_B: {mean_square: reference.q2_ref - plant.q2, unit: mrad^2}
  # more: mean and max |e|, rms torque, chattering (total variation per second), path
  mean_abs_e_A: {mean_abs: reference.q1_ref - plant.q1, unit: mrad, label: mean |e_A|, group: more}
  max_abs_e_A: {max_abs: reference.q1_ref - plant.q1, unit: mrad, label: max |e_A|, group: more}
  rms_tau_A: {rms: controller.tau1, unit: N.m, label: rms tau_A, group: more}
  chattering_A: {total_variation_rate: controller.tau1, unit: N.m/s, label: chattering tau_A, group: more}
  mean_abs_e_B: {mean_abs: reference.q2_ref - plant.q2, unit: mrad, label: mean |e_B|, group: more}
  max_abs_e_B: {max_abs: reference.q2_ref - plant.q2, unit: mrad, label: max |e_B|, group: more}
  rms_tau_B: {rms: controller.tau2, unit: N.m, label: rms tau_B, group: more}
  chattering_B: {total_variation_rate: controller.tau2, unit: N.m/s, label: chattering tau_B, group: more}
  rms_path_error: {rms: "hypot(plant.x - reference.x_ref, plant.y - reference.y_ref)", unit: mm, label: rms path error, group: more}
  max_path_error: {max: "hypot(plant.x - reference.x_ref, plant.y - reference.y_ref)", unit: mm, label: max path error, group: more}

figures:
  joints:
    title: joint positions against reference (Figs. 7, 11)
    panels:
      - {signals: [plant.q1], reference: [reference.q1_ref], ylabel: "A: q1 (rad)"}
      - {signals: [plant.q2], reference: [reference.q2_ref], ylabel: "B: q2 (rad)"}
  errors:
    title: tracking error (Figs. 8, 12)
    panels:
      - {signals: [reference.q1_ref - plant.q1], ylabel: "A: e (rad)"}
      - {signals: [reference.q2_ref - plant.q2], ylabel: "B: e (rad)"}
  torques:
    title: control torque
    panels:
      - {signals: [controller.tau1], ylabel: "A: tau (N.m)"}
      - {signals: [controller.tau2], ylabel: "B: tau (N.m)"}
  path:
    title: end-effector path (Figs. 10, 14)
    xy: {x: plant.x, y: plant.y, x_ref: reference.x_ref, y_ref: reference.y_ref, scale: 1e3, xlabel: x (mm), ylabel: y (mm)}
