"""The distinct-element simulator (Cole et al., skating paper, eqs 1-11), 2-D.

Read in this order: :mod:`.kernels` (the jitted step: joints, drives, ground), :mod:`.integrate`
(the Python driver: time step, chunks, progress, errors), :mod:`.model` (a body as kernel arrays),
:mod:`.stiffness` (springs, dashpots and the stability limit), :mod:`.drives` (torques, angle
tracking, range limits), :mod:`.contact` (the floor), :mod:`.state` (initial states), :mod:`.jit`
(the fastmath policy).  The public API is :mod:`sim.simulation`.
"""
