# cosim tune scenarios/tuned.yaml --variant rbf: objective 0.883031 -> 0.000448226 in 37 evaluations
controller.gamma: 7.05717825208928
controller.Kv: 0.5495235323049735
controller.lambda: 1999.9999999999998
