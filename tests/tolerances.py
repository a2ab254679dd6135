"""Named tolerances for the test suite, each with its unit and its reason.

Every comparison with an oracle states which oracle (and which reading of it)
a tolerance is for; see docs/architecture.md, "Oracles".
"""

#: [m] FK position against a double-precision oracle (roboticstoolbox-python,
#: pytransform3d, PyBullet's exact COM fields): a 6-link chain of products
#: accumulates a few ulps of metre-sized numbers.
FK_ATOL_M = 1e-12
#: [rad, or unitless rotation-matrix entries] same oracles, rotation part.
ROT_ATOL_RAD = 1e-12
#: [m] PyBullet's getLinkState link-frame fields (4, 5) are rounded to single
#: precision: float32 spacing near 1 m is 6e-8, so 1e-6 bounds a chain of them.
BULLET_F32_ATOL_M = 1e-6
#: [rad] the same, for orientations read from the float32 quaternion.
BULLET_F32_ATOL_RAD = 1e-6
#: [m or rad] central finite differences with step FD_STEP: truncation error
#: O(h^2) ~ 1e-12 plus rounding O(eps/h) ~ 1e-10 per metre of reach.
JACOBIAN_FD_ATOL = 1e-7
#: [rad or m] finite-difference step for the Jacobian check.
FD_STEP = 1e-6
#: [m] IK: FK of every returned closed-form solution reproduces the target.
IK_ATOL_M = 1e-10
#: [rad] same, rotation.
IK_ATOL_RAD = 1e-10
#: [m or rad] the other side of BULLET_F32_ATOL_M: PyBullet's link-frame fields
#: (4, 5) of a built-in arm miss our FK by MORE than this somewhere over 20
#: configurations (measured 3.8e-8 m on UR5), which shows they are rounded to
#: float32; a double-precision reading misses by ~1e-15.
BULLET_F32_VISIBLE = 1e-10
#: [m, rad, or rotation-matrix entries] a vendor URDF read through PyBullet's
#: exact COM fields with the inertial frame removed: vendor files write pi/2
#: as 1.57079632679 (off by 4.9e-12 per joint); franka_panda/panda.urdf
#: measured 1.7e-11 against the panda table over 50 configurations.
VENDOR_EXACT_ATOL = 1e-10
#: [rad or m] a planned trajectory passes each waypoint: the waypoint is a
#: grid point, so q(waypoint_time) is the spline at its knot (a few ulps).
TRAJ_WAYPOINT_ATOL = 1e-9
#: [rad/s or m/s] qd against central differences of the sampled q with step
#: TRAJ_FD_STEP: q is C1 in time, qdd jumps at toppra's grid points, so a
#: stencil across a jump errs by up to h * |jump| / 2 ~ 1e-6 * 40 / 2 = 2e-5.
TRAJ_FD_ATOL = 5e-5
#: [s] time step of those central differences.
TRAJ_FD_STEP = 1e-6
#: [fraction of the limit] qd, qdd and jerk of a jerk-limited plan against
#: central differences (step 1e-4 s) of q, qd and qdd, inside the intervals
#: where the jerk is smooth: the stencil's error h^2/6 * (next derivative)
#: is ~1e-8 * 1e6 / 6 / 7500 ~ 2e-7 of jmax; a spline knot crossed inside the
#: stencil jumps d3q/ds3, which the median ignores.
TRAJ_JERK_FD_RTOL = 1e-4
#: [s] Ruckig's duration of a one-joint rest-to-rest move against the closed
#: form d/v + v/a + a/j: Ruckig solves its profile to about 1e-12 s.
TRAJ_RUCKIG_TIME_ATOL = 1e-9
#: [rad] a closed-form solution "is" a given configuration when every joint
#: agrees modulo 2 pi to this: far above the solver's rounding (~1e-14) and
#: the wrist's near-singular conditioning (eps / sin(theta5)), far below any
#: distinct branch.
IK_MATCH_ATOL_RAD = 1e-6
#: [m or rad per rad] smallest singular value of the Jacobian that counts as
#: singular at a configuration built to be exactly singular (rounding ~1e-15).
IK_SINGULAR_SIGMA = 1e-9
#: [fraction of duration] toppra "ties" a stop-at-every-waypoint baseline when
#: it rests at every inner waypoint (the binding joint reverses there, so the
#: baseline is already optimal): toppra's grid then costs ~1e-5 of duration.
TRAJ_TIE_RTOL = 1e-3
