# cosim tune scenarios/tuned.yaml --variant cmac_smc: objective 2.07373 -> 0.450739 in 90 evaluations
controller.K: 0.21403363531423203
controller.lambda: 550.9835598702017
