# The rig (scenarios/rig_nominal.yaml: fivebar + srv02 + encoders) driven open loop in
# volts by the excitation component, for identification (issue 20): no controller, no
# voltage stage. Upright (the closed-loop pose) the arm is an inverted pendulum, unstable
# open loop (it reaches the closure singularity in under 2 s), so the experiment runs it
# hanging at its stable equilibrium under gravity: assembly mode -1 (the distal joint
# below), where gravity's stiffness (0.15 N.m/rad) also makes the link masses visible.
# Run: cosim run scenarios/rig_identification.yaml   (results in results/rig_identification/)
name: rig_identification
description: "Rig open loop in volts: PRBS and chirp voltages at the hanging equilibrium"
start_time: 0.0
stop_time: 10.0
step_size: 0.001        # s, the rig's 1 kHz sample rate (= encoder.T_s)
algorithm: gauss_seidel
backend: auto

components:
  plant:
    component: fivebar
    parameters:
      # as rig_nominal.yaml: J1, J2 carry the reflected rotor inertia eta_g Kg^2 Jm, Lm = 0
      # (srv02 models the motor's damping)
      J1: 0.0018072654166666668
      J2: 0.0018072654166666668
      Lm1: 0.0
      Lm2: 0.0
      mode: -1
      # the equilibrium g(q) = 0 of the default links (tip at (0.0635, -0.244) m)
      q1_0: -1.4392783898417691
      q2_0: -1.7023142637480242
    inputs: {tau_d1: 0.0, tau_d2: 0.0}
  srv02:
    component: srv02              # SRV02 manual values, high gear; tau_c = 0.02 N.m
  encoder:
    component: encoder            # 4096 counts a turn, 50 Hz filtered derivative, T_s = 1 ms
  excitation:
    component: excitation         # replaced by each variant below
    options: {signal: prbs, channels: 2, unit: V}

initial:                # encoders count from the plant's initial pose
  - plant.q1 -> encoder.q1_0
  - plant.q2 -> encoder.q2_0

connections:
  - excitation.u1 -> srv02.v1
  - excitation.u2 -> srv02.v2
  - plant.dq1 -> srv02.dq1
  - plant.dq2 -> srv02.dq2
  - srv02.tau1 -> plant.tau1
  - srv02.tau2 -> plant.tau2
  - plant.q1 -> encoder.q1
  - plant.q2 -> encoder.q2

record:
  - excitation.u1
  - excitation.u2
  - encoder.q1_m
  - encoder.q2_m
  - encoder.dq1_m
  - encoder.dq2_m
  - plant.q1
  - plant.q2
  - plant.dq1
  - plant.dq2
  - plant.x
  - plant.y
  - srv02.i1
  - srv02.i2
  - srv02.tau1
  - srv02.tau2

variants:
  prbs:
    label: PRBS voltages
    components:
      excitation:
        component: excitation
        # order 10: one period is 1023 bits = 10.23 s at 10 ms a bit; channel B is the
        # same sequence shifted by half a period (uncorrelated with A)
        options: {signal: prbs, channels: 2, order: 10, seed: 1, unit: V}
        parameters: {amplitude: 2.0, bit_period: 0.01}
  chirp:
    label: logarithmic chirp voltages
    components:
      excitation:
        component: excitation
        options: {signal: chirp, channels: 2, sweep: logarithmic, unit: V}
        parameters: {amplitude: 1.0, f0: 0.5, f1: 20.0, duration: 10.0}

metrics:
  rms_v_A: {rms: excitation.u1, label: rms v_A}
  rms_v_B: {rms: excitation.u2, label: rms v_B}
  std_q1: {std: encoder.q1_m, label: std q1_m}
  std_q2: {std: encoder.q2_m, label: std q2_m}
  max_abs_dq1: {max_abs: plant.dq1, label: max |dq1|}
  max_abs_dq2: {max_abs: plant.dq2, label: max |dq2|}
  rms_i1: {rms: srv02.i1, label: rms i1}
  rms_i2: {rms: srv02.i2, label: rms i2}

figures:
  voltages:
    title: excitation voltages
    panels:
      - {signals: [excitation.u1], ylabel: "A: v (V)"}
      - {signals: [excitation.u2], ylabel: "B: v (V)"}
  joints:
    title: measured motor angles
    panels:
      - {signals: [encoder.q1_m], reference: [plant.q1], ylabel: "A: q1_m (rad)"}
      - {signals: [encoder.q2_m], reference: [plant.q2], ylabel: "B: q2_m (rad)"}
  currents:
    title: armature currents
    panels:
      - {signals: [srv02.i1], ylabel: "A: i (A)"}
      - {signals: [srv02.i2], ylabel: "B: i (A)"}
  path:
    title: end-effector path
    xy: {x: plant.x, y: plant.y, scale: 1e3, xlabel: x (mm), ylabel: y (mm)}
