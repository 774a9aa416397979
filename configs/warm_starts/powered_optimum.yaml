schema: biped_drake.warm_start/1
note: 'Parameters of the step `biped-drake optimize --config configs/readings/powered_optimum.yaml` finds
  from the default guess (baseline b: K = 0, every motor on, the swing hip and knee polynomials, the least-norm
  DSP split; SSP/DSP1/DSP2 0.5/0.5/0.5 s, exact gradients). A starting point only: `optimize --warm-start`
  re-solves from it and the evaluator re-checks. Layout: biped_drake/design/optimizer/steplayout.py (Layout, the
  swing block last); written by biped_drake.design.optimizer.warm_start.save_warm_start.'
config: configs/readings/powered_optimum.yaml
spring_mode: linear
free_rest_angles: true
J: 0.3285520038300306
durations_s:
- 0.5
- 0.5
- 0.5
parameters:
- -0.16936191315
- 0.280829167373
- -0.24128218598
- 0.163556427349
- -0.146644379002
- 0.116114116519
- -0.035416038853
- -0.034728072778
- -0.040495433414
- -0.043236570151
- 0.035301777796
- -0.015279179132
- 0.017828529652
- -0.049233879797
- 0.04706215938
- -0.011137846889
- -0.021305097328
- 0.056486276152
- -0.065587617797
- 0.027933488054
- 0.015322210469
- -0.037966952145
- 0.039297514612
- -0.013025472075
- 0.048087033874
- 0.523397408506
- 0.398054472641
- 0.077599547082
- -0.028035662598
- 0.080235948387
- -0.001490353583
- -0.013865505179
- 0.024793097145
- -0.03784052968
- -0.006833555562
- 0.004013009817
- 0.017002881295
- -0.043579021043
- -0.005937595422
- 0.004868667374
- 0.003241381626
- -0.029514231108
- 0.0
- 0.0
- 0.0
- 0.318908335096
- 0.591096898965
- 0.180204896244
- 0.124495352838
- -0.154541347688
- 0.089699148979
- 0.014683385242
- 0.143817206841
- 0.041277536033
- -0.150085606182
- 0.124680664982
