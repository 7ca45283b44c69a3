# The rig as identified by: cosim fit scenarios/identify_rig.yaml --out results/identify_rig
# (copied from results/identify_rig/parameters.yaml; see docs/identification.md)
plant.J1: 0.002168805697488409
plant.J2: 0.0021691772271836066
srv02.Beq: 0.019518761968383747
srv02.tau_c: 0.025976135435145757
srv02.Rm: 2.8602546230670236
plant.m3: 0.07148880344722804
