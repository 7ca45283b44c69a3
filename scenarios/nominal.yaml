# Table III: tracking without uncertainty, four controllers
# Run: cosim run scenarios/nominal.yaml   (results in results/nominal/)
name: nominal
description: "Table III: tracking without uncertainty, four controllers"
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
    inputs: {tau_d1: 0.0, tau_d2: 0.0}   # no uncertainty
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

# record: left out, so every output of every unit is recorded: the controllers' own
# signals (cmac_sd's ds1, ds2; the others' s1, s2) included

variants:
  cmac_sd:
    label: CMAC with signed distance
    components: {controller: {component: cmac_sd}}
  cmac_smc:
    label: CMAC with SMC
    components: {controller: {component: cmac_smc}}
  rbf:
    label: RBF
    components: {controller: {component: rbf}}
  pd:
    label: PD
    components: {controller: {component: pd}}

notes:                  # printed under the table, kept in run.json and the report
  - "CMAC with signed distance matches PD here: at the paper's Table II learning rates its
    weights barely move in 10 s (components/cmac_sd/readme.md). scenarios/learning.yaml runs
    it with 1e4 times faster learning, scenarios/tuned.yaml with gains from cosim tune (mse
    10 times below PD's)."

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

# Requirements the paper implies (docs/requirements.md says where each bound comes from):
# the torque stays below the motor limit tau_max (the stability argument assumes no
# saturation, so reaching the limit fails), the error after the start transient stays
# below one count of the rig's 4096-count encoder (2 pi / 4096 rad = 1.534 mrad: what the
# paper's rig can resolve).
requirements:
  - id: torque_A
    text: joint A torque below the motor limit tau_max (never saturated)
    always: abs(controller.tau1) < controller.tau_max
  - id: torque_B
    text: joint B torque below the motor limit tau_max (never saturated)
    always: abs(controller.tau2) < controller.tau_max
  - id: track_A
    text: joint A error below one encoder count from 1 s to the end
    always: abs(reference.q1_ref - plant.q1) < 1.534 mrad
    window: [1.0, 10.0]
  - id: track_B
    text: joint B error below one encoder count from 1 s to the end
    always: abs(reference.q2_ref - plant.q2) < 1.534 mrad
    window: [1.0, 10.0]

figures:
  # colours are fixed per variant; a switching torque is drawn first, thin and translucent
  joints:
    title: joint positions against reference (Figs. 7, 11)
    panels:
      - {signals: [plant.q1], reference: [reference.q1_ref], ylabel: "A: q1 (rad)"}
      - {signals: [plant.q2], reference: [reference.q2_ref], ylabel: "B: q2 (rad)"}
  errors:
    title: tracking error (Figs. 8, 12); start and steady
    zoom: [[0, 0.5], [8, 10]]
    panels:
      - {signals: [reference.q1_ref - plant.q1], unit: mrad, ylabel: "A: e (mrad)"}
      - {signals: [reference.q2_ref - plant.q2], unit: mrad, ylabel: "B: e (mrad)"}
  errors_by_variant:
    title: tracking error, one column per controller (shared axes)
    layout: columns
    panels:
      - {signals: [reference.q1_ref - plant.q1], unit: mrad, ylabel: "A: e (mrad)"}
      - {signals: [reference.q2_ref - plant.q2], unit: mrad, ylabel: "B: e (mrad)"}
  error_differences:
    title: "tracking error minus PD's: where the curves coincide"
    zoom: [[0, 0.5]]
    panels:
      - {signals: [reference.q1_ref - plant.q1], baseline: pd, unit: mrad, ylabel: "A: e - e_PD (mrad)"}
      - {signals: [reference.q2_ref - plant.q2], baseline: pd, unit: mrad, ylabel: "B: e - e_PD (mrad)"}
  cmac_sd_minus_pd:
    title: "CMAC with signed distance minus PD (urad): what its learning adds in 10 s"
    variants: [cmac_sd, pd]
    panels:
      - {signals: [reference.q1_ref - plant.q1], baseline: pd, unit: urad, ylabel: "A: e - e_PD (urad)"}
      - {signals: [reference.q2_ref - plant.q2], baseline: pd, unit: urad, ylabel: "B: e - e_PD (urad)"}
  torques:
    title: control torque, one column per controller, limits +-tau_max
    layout: columns
    panels:
      - {signals: [controller.tau1], limits: [controller.tau_max, -controller.tau_max], ylabel: "A: tau (N.m)"}
      - {signals: [controller.tau2], limits: [controller.tau_max, -controller.tau_max], ylabel: "B: tau (N.m)"}
  torque_differences:
    title: "control torque minus PD's, the smooth controllers (cmac_smc's chatter: see torques)"
    variants: [cmac_sd, rbf, pd]
    zoom: [[0, 0.5]]
    panels:
      - {signals: [controller.tau1], baseline: pd, ylabel: "A: tau - tau_PD (N.m)"}
      - {signals: [controller.tau2], baseline: pd, ylabel: "B: tau - tau_PD (N.m)"}
  path_error:
    title: path error |p - p_ref| against time
    zoom: [[0, 0.5]]
    panels:
      - {signals: ["hypot(plant.x - reference.x_ref, plant.y - reference.y_ref)"], unit: mm, ylabel: "path error (mm)"}
  controller_signals:
    title: "the controllers' own signals: cmac_sd's signed distance ds, the others' sliding variable s"
    layout: columns
    panels:
      - {signals: [controller.ds1, controller.s1], optional: true, ylabel: "A: ds (rad) or s (rad/s)"}
      - {signals: [controller.ds2, controller.s2], optional: true, ylabel: "B: ds (rad) or s (rad/s)"}
  path:
    title: end-effector path (Figs. 10, 14)
    xy: {x: plant.x, y: plant.y, x_ref: reference.x_ref, y_ref: reference.y_ref, unit: mm, xlabel: x (mm), ylabel: y (mm)}
