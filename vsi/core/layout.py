"""Every index layout of the kernels, with one comment and unit per entry: the status and
failure codes, the histories, info vectors and work rows of the one-vehicle kernel
(:mod:`vsi.core.integrator`, :mod:`vsi.core.step`) and of the train kernel
(:mod:`vsi.core.train_integrator`, :mod:`vsi.core.train_step`).

The blocks and the run's scalars are named records instead (:mod:`vsi.core.records`). The
work arrays stay vectors rather than scalars, because a jitted call with more than 30
arguments is compiled by Python as a call on a packed tuple, and numba then counts a
reference to every array of the tuple at every call (two atomic updates each).
"""

# --- the one-vehicle kernel (vsi.core.integrator, vsi.core.step) ---------------------------
# status codes of a run, both kernels (names and messages: vsi.run.result)
(RUNNING,       # still going (never returned)
 EXITED,        # the contact point (a train's last block) passed the end of the last span
 STALLED,       # Ydot <= 0 on the guideway under free motion
 DIVERGED,      # a step failed, see FAIL_*
 TIME_LIMIT,    # t_max or max_steps reached
 CONTACT_LOST,  # a wheel's vertical contact force changed sign, with stop_on_contact_loss
 ) = range(6)
# why a run DIVERGED (info[I_FAIL_CAUSE], info[TI_FAIL_CAUSE])
(FAIL_NONE,       # it did not
 FAIL_NEWTON,     # Newton did not converge within its iterations at six halvings of the step
 FAIL_NONFINITE,  # a value became non-finite (in the step or the state after it)
 FAIL_LANDING,    # the step could not be made to land on the span end
 ) = range(4)

# history columns, one row per step (two at a change of span or of kinematics); "over the
# step" values belong to the step ending at the row. Both kernels' histories begin with the
# same columns, H_T .. H_ITER (the train kernel's TH_* of the same names are these), so that
# the code reading them (vsi.run.history) is one; each kernel's own columns follow.
(H_T,        # t (s)
 H_Y,        # Y, the contact point (a train's first block's) (m)
 H_YDOT,     # Ydot (m/s)
 H_KV,       # kinetic energy of the vehicle or the blocks, translation and rotation (J)
 H_KB,       # kinetic energy of the structure, the spans left behind included (J)
 H_UB,       # strain energy of the structure, the spans left behind included (J)
 H_WEXT,     # work of the applied forces and torques, from the actual positions (J)
 H_WDRV,     # work of the drive under prescribed motion, int P dY (J)
 H_WIMP,     # work of the drive's impulses at projections (J)
 H_DISS,     # energy dissipated by the structure's damping (J)
 H_IMPACT,   # Carnot losses at changes of span or kinematics (J)
 H_JUMP,     # work of the applied forces through position jumps at those changes (J)
 H_NUMDISS,  # O(dt^2) consistency projections before those changes, not booked (J)
 H_P,        # drive force over the step, prescribed motion (N), NaN under free motion
 H_VMID,     # dY / dt over the step (m/s)
 H_ITER,     # Newton iterations of the step (1)
 N_COMMON) = range(17)
# the one-vehicle kernel's own columns, hist[r, H_*]
(H_SPAN,     # the span the contact point is on, from 1 (1)
 H_U1C,      # u1 at the contact point (m)
 H_U2C,      # u2 at the contact point (m)
 H_MID,      # u2 at the first span's midspan (m)
 H_FC1,      # contact force on the guideway along it, over the step (N)
 H_FC2,      # contact force on the guideway across it, over the step (N)
 H_Y1,       # y1, the vehicle's position along the guideway (m)
 H_Y2,       # y2, the vehicle's height (m)
 H_DRIFT,    # max |ydot - J xdot|, the velocities' distance from the constraint (m/s)
 H_KBF,      # kinetic energy of the spans left behind, at the instant each was left (J)
 H_UBF,      # strain energy of the spans left behind, likewise (J)
 N_HIST) = range(N_COMMON, N_COMMON + 12)

# info vector info[I_*] of the one-vehicle kernel
(I_STATUS,       # status code (1)
 I_NROWS,        # valid rows of the history (1)
 I_T,            # t at the end (s)
 I_Y,            # Y at the end (m)
 I_EXIT_SPEED,   # Ydot when the contact point reached the end of the last span (m/s)
 I_E_STRUCT,     # energy in the structure at the exit (J)
 I_LOST,         # 1 where a wheel's vertical contact force changed sign, else 0 (1)
 I_LOST_AT,      # Y where it first did (m)
 I_MIN_U2,       # smallest u2 anywhere, at any time (m)
 I_FAIL_T,       # t at the start of the step that failed (s)
 I_FAIL_CAUSE,   # FAIL_* (1)
 N_INFO) = range(12)

# rows of the work array wk[W_*, a] of vsi.core.step.newton_step: vectors on the
# neighbourhood D of the contact point (entry a: structural DOF Dg[a])
(W_QD,   # q on D at the start of the step (m)
 W_VQD,  # qdot on D at the start of the step (m/s)
 W_DFD,  # (A^-1 bn)[D], the structure's free increment (m)
 W_P,    # p = dq[D], the unknowns (m)
 W_C1,   # G1q on D, discrete derivative of y1 in q (1)
 W_C2,   # G2q on D, of y2 (1)
 W_GAM,  # gam = G1q lam1 + G2q lam2, the contact's load on D (N)
 W_GL,   # gam of the last correction, linearised (N)
 W_U1,   # 2 M / dt^2 G1q (N/m)
 W_U2,   # 2 M / dt^2 G2q (N/m)
 W_J1,   # dphi1/dq at the end of the step (1)
 W_J2,   # dphi2/dq at the end of the step (1)
 W_FY,   # d gam / dY (N/m)
 W_EY,   # d (Y row) / dp (N/m)
 W_Z1,   # W_DD U1 (1)
 W_Z2,   # W_DD U2 (1)
 W_WF,   # W_DD fY, then the Schur column (m/m)
 W_RP,   # the structure's residual, then its correction (m)
 W_Q1,   # q1 = q + p on D (m)
 W_QB,   # q_bar = q + p / 2 on D (m)
 N_WORK) = range(21)

# --- trains (vsi.core.train_integrator) -------------------------------------------------
# block state st[k, S_*]: the block's physical coordinates (the kernel's node values)
(S_G1,     # g1_k = y1_k - (Y - p_k), kept apart from Y for its precision (m)
 S_G2,     # g2_k = y2_k - Rbar_k (m)
 S_VY1,    # ydot1_k (m/s)
 S_VY2,    # ydot2_k (m/s)
 S_Z,      # z_k - Rbar_k, the sprung mass's height above its rest height at entry (m)
 S_VZ,     # zdot_k (m/s)
 S_L1,     # lambda1_k: minus the contact force along the guideway, last step (N)
 S_L2,     # lambda2_k: minus the contact force across the guideway, last step (N)
 S_G1Y,    # G1Y_k, discrete derivative of y1_k in Y over the last step (1)
 S_G2Y,    # G2Y_k, the same of y2_k (1)
 S_IMP,    # Carnot loss booked to the block (J)
 S_AZ,     # largest |zddot_k| so far (m/s^2)
 S_LOST,   # Y at which a wheel's vertical contact force first changed sign (m), NaN: never
 S_R,      # r(S_k), the track profile under the block at the start of the step (m; 0: smooth)
 S_RS,     # r'(S_k) there (1)
 N_BS) = range(16)

# train history columns th[r, TH_*]: the common ones (H_T .. H_ITER above, for the blocks
# and the structure), then the train's own
(TH_T, TH_Y, TH_YDOT, TH_KV, TH_KB, TH_UB, TH_WEXT, TH_WDRV, TH_WIMP, TH_DISS, TH_IMPACT,
 TH_JUMP, TH_NUMDISS, TH_P, TH_VMID, TH_ITER) = (H_T, H_Y, H_YDOT, H_KV, H_KB, H_UB, H_WEXT,
                                                H_WDRV, H_WIMP, H_DISS, H_IMPACT, H_JUMP,
                                                H_NUMDISS, H_P, H_VMID, H_ITER)
(TH_KS,      # kinetic energy of the sprung masses (J)
 TH_US,      # energy of the suspension springs, 1/2 k (z - y2 - e)^2 (J)
 TH_DISSS,   # energy dissipated by the suspensions' dashpots (J)
 TH_NON,     # blocks on the guideway (1)
 N_TH) = range(N_COMMON, N_COMMON + 5)

# train totals tot[T_*] over the blocks (kept by the time loop, changed at changes of kinematics)
(T_IY,     # sum of I_k / R_k^2 (kg)
 T_SM,     # sum of the sprung masses (kg)
 T_TR,     # sum of T_k / R_k (N)
 T_MOFF,   # sum of M_k of the blocks on rigid ground: y1 = Y - p_k moves with Ydot (kg)
 T_F1OFF,  # sum of F1_k of those blocks (N)
 N_TOT) = range(6)
# the blocks on the guideway are rng = (k_lo, k_hi): k_lo <= k < k_hi (positions increase
# towards the rear, so those ahead have departed and those behind are on the approach)

# train info vector ti[TI_*]
(TI_STATUS, TI_NROWS, TI_T, TI_Y, TI_EXIT_SPEED, TI_E_STRUCT, TI_MIN_U2, TI_FAIL_T,
 TI_NSTEPS, TI_FAIL_CAUSE, N_TI) = range(11)
# TI_FAIL_CAUSE: why a run DIVERGED, FAIL_* above (messages: vsi.run.result)

# the train step's structural vectors X[r] (length n_dofs; vsi.core.train_step)
(X_RHS,    # right-hand side of the structure's increment (N)
 X_DQ,     # dq, the increment over the step (m, rad)
 X_Q1,     # q1 = q + dq, the end of the step (m, rad)
 X_QBAR,   # q_bar = q + dq / 2, the midpoint (m, rad)
 X_MV,     # M_b qdot at the start of the step (N s)
 X_KQ,     # K q at the start of the step (N)
 N_X) = range(7)

# the compliance window (vsi.core.window): header entries of its DOF table's last row,
# wel[n_elements, WIN_*]
(WIN_FIRST,  # first element of the window (1)
 WIN_LAST,   # last element of the window (1)
 WIN_NDOF,   # number of its DOFs, the order of S (1); 0: no window
 WIN_AXIAL,  # 1 where the axial DOFs are in the window (a block with alpha != 0), else 0
 WIN_ON,     # 1 where this step's factor is the window's (set by the time loop), else 0
 ) = range(5)
