"""Layouts of the parameter vectors the kernels take (:func:`vsi.core.integrator.integrate`,
:func:`vsi.core.step.newton_step`): named indices into ``veh`` (the vehicle) and ``opt``
(the solver options).

Vectors rather than scalars, because a jitted call with more than 30 arguments is compiled
by Python as a call on a packed tuple, and numba then counts a reference to every array of
the tuple at every call (two atomic updates each).
"""

# vehicle parameter vector
V_M, V_IY, V_TR, V_RBAR, V_F1, V_F2, V_ALPHA, V_BETA, V_SO, V_WHEEL, N_VEH = range(11)
# solver option vector
(O_V0, O_DT, O_TMAX, O_MAXSTEPS, O_TOL, O_MAXIT, O_STOPLOSS, O_PRESCRIBED, O_QSCALE,
 O_YSCALE, O_DTAX, O_SPE, N_OPT) = range(13)
