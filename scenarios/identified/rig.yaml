# The rig as identified by: cosim fit scenarios/identify_rig.yaml --out results/identify_rig
# (copied from results/identify_rig/parameters.yaml; see docs/identification.md)
plant.J1: 0.0021671818844369015
plant.J2: 0.0021700432928320433
srv02.Beq: 0.019524345577526213
srv02.tau_c: 0.025969657676625013
srv02.Rm: 2.860424871336674
plant.m3: 0.0714829968680408
