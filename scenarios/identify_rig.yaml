# Identify the rig (issue 20) from the open-loop logs of rig_identification.yaml, then check
# the identified model on a held-out closed-loop log. The logs in logs/ were simulated at a
# "true" rig (J1 J2 +20 %, Beq tau_c +30 %, Rm +10 %, m3 +10 %) by
#   python -m cosim.analysis.identification logs
# and hold what a rig measures: voltages, 4096-count encoder angles (read with one count of
# noise before quantisation), currents + 5 mA noise.
# Run: cosim fit scenarios/identify_rig.yaml --out results/identify_rig
# Walk-through: docs/identification.md
name: identify_rig
description: "Rig identification: J1, J2, Beq, tau_c, Rm, m3 from PRBS and chirp voltages"
# As a scenario (cosim run) it replays the logged voltages into the rig of
# rig_identification.yaml at the parameters it is given (defaults, or parameter_files:
# with the identified ones), the measured angles and currents beside it as references.
start_time: 0.0
stop_time: 10.0
step_size: 0.001
algorithm: gauss_seidel
backend: auto

components:
  plant:
    component: fivebar
    parameters:             # as rig_identification.yaml
      J1: 0.0018072654166666668
      J2: 0.0018072654166666668
      Lm1: 0.0
      Lm2: 0.0
      mode: -1
      q1_0: -1.4392783898417691
      q2_0: -1.7023142637480242
    inputs: {tau_d1: 0.0, tau_d2: 0.0}
  srv02:
    component: srv02
  encoder:
    component: encoder
  log:
    component: table        # the measured log: v1 v2 drive the motors; q1 q2 i1 i2 compared
    options: {file: logs/id_prbs.parquet}

initial:
  - plant.q1 -> encoder.q1_0
  - plant.q2 -> encoder.q2_0

connections:
  - log.v1 -> srv02.v1
  - log.v2 -> srv02.v2
  - plant.dq1 -> srv02.dq1
  - plant.dq2 -> srv02.dq2
  - srv02.tau1 -> plant.tau1
  - srv02.tau2 -> plant.tau2
  - plant.q1 -> encoder.q1
  - plant.q2 -> encoder.q2

record: [log.v1, log.v2, log.q1, log.q2, log.i1, log.i2, encoder.q1_m, encoder.q2_m,
         plant.q1, plant.q2, srv02.i1, srv02.i2]

variants:
  prbs:
    label: PRBS log
    components: {log: {component: table, options: {file: logs/id_prbs.parquet}}}
  chirp:
    label: chirp log
    components: {log: {component: table, options: {file: logs/id_chirp.parquet}}}

metrics:                    # how far the model is from the measurements
  rms_dq1: {rms: encoder.q1_m - log.q1, unit: mrad, label: rms q1 model - log}
  rms_dq2: {rms: encoder.q2_m - log.q2, unit: mrad, label: rms q2 model - log}
  rms_di1: {rms: srv02.i1 - log.i1, unit: mA, label: rms i1 model - log}
  rms_di2: {rms: srv02.i2 - log.i2, unit: mA, label: rms i2 model - log}

figures:
  joints:
    title: model against the measured angles
    panels:
      - {signals: [encoder.q1_m], reference: [log.q1], ylabel: "A: q1 (rad)"}
      - {signals: [encoder.q2_m], reference: [log.q2], ylabel: "B: q2 (rad)"}
  currents:
    title: model against the measured currents
    panels:
      - {signals: [srv02.i1], reference: [log.i1], ylabel: "A: i (A)"}
      - {signals: [srv02.i2], reference: [log.i2], ylabel: "B: i (A)"}

fit:
  parameters:                       # from the defaults, within a factor 3 either way
    plant.J1: {relative: 3, log: true}
    plant.J2: {relative: 3, log: true}
    srv02.Beq: {relative: 3, log: true}
    srv02.tau_c: {relative: 3, log: true}
    srv02.Rm: {relative: 3, log: true}
    plant.m3: {relative: 3, log: true}
  experiments:
    prbs:
      scenario: rig_identification.yaml
      variant: prbs
      log: logs/id_prbs.parquet
      drive: {srv02.v1: v1, srv02.v2: v2}     # the applied voltages replace the excitation
      compare:
        # noise: read-out noise of one count (res = 2 pi / 4096) added before quantisation, plus
        # the count's uniform error: sqrt(res^2 + res^2/12) = 1.5966e-3 rad
        # (cosim.analysis.identification.ANGLE_NOISE, angle_noise_level; docs/identification.md)
        encoder.q1_m: {column: q1, noise: 1.5966e-3}
        encoder.q2_m: {column: q2, noise: 1.5966e-3}
        srv02.i1: {column: i1, noise: 0.005}  # the current sensors' noise (A)
        srv02.i2: {column: i2, noise: 0.005}
      # the rig hangs at ITS equilibrium, not at the defaults' (scenario start): estimate it
      estimate_initial: [plant.q1_0, plant.q2_0]
      set: {encoder.quantised: 0}           # fit through the exact angle (a quantiser's derivative is 0)
    chirp:
      scenario: rig_identification.yaml
      variant: chirp
      log: logs/id_chirp.parquet
      drive: {srv02.v1: v1, srv02.v2: v2}
      compare:
        encoder.q1_m: {column: q1, noise: 1.5966e-3}
        encoder.q2_m: {column: q2, noise: 1.5966e-3}
        srv02.i1: {column: i1, noise: 0.005}
        srv02.i2: {column: i2, noise: 0.005}
      estimate_initial: [plant.q1_0, plant.q2_0]
      set: {encoder.quantised: 0}
    closed_loop:                            # held out: cmac_sd tracking the circle on the rig
      scenario: rig_nominal.yaml
      variant: cmac_sd
      log: logs/closed_cmac_sd.parquet
      compare:
        encoder.q1_m: {column: q1, noise: 1.5966e-3}
        encoder.q2_m: {column: q2, noise: 1.5966e-3}
        srv02.i1: {column: i1, noise: 0.005}
        srv02.i2: {column: i2, noise: 0.005}
      validation: true
  starts: 1
  max_evaluations: 50
