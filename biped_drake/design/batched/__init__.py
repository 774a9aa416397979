"""The batched rigid-body model the optimizer evaluates: the planar biped's dynamics on many
parameter vectors at once (`planar`), a step's phases on it (`stepmodel`, with the swing leg's
compiled kernel `swing_kernel`), and their exact gradients by JAX (`exact`)."""
