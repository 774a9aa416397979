"""The optimizer: a step's parameters (`steplayout`) shot into phases on the batched model
(`shooting`), solved by SNOPT or IPOPT (`nlp`) on subsets of the parameters and rows (`subset`,
with `screening`, `scaling` and `bounds`), the per-config cache it runs on (`step_models`), and
the methods: the paper's procedure (section IV, Fig. 4: K on a grid, the phases one after another,
ZMP relaxed, then checked), the simultaneous one (every phase and K in one program, ZMP
enforced), the composite re-solve and the parallel-elastic fit. A solved step becomes a Gait in
`solution`; `warm_start` reads and writes starting points."""
