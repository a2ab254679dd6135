"""Lesson 10: Precision, drift and orthonormalization.

Learning goals
--------------
1. Measure how a rotation matrix drifts away from orthonormal when it is
   updated by repeated products, in float64 and float32, and what that drift
   means at the tool.
2. Repair a drifted matrix with the SVD (``sandbox.spatial.orthonormalize``,
   the nearest rotation), and recognise the det = -1 case, where "repairing"
   hides a left-handed frame.
3. Compare with library routines: scipy's ``Rotation.from_matrix`` and
   pytransform3d's ``norm_matrix`` (Gram-Schmidt) and
   ``robust_polar_decomposition``.

MATLAB habit being unlearned
----------------------------
Accumulating ``R = R * dR`` in a loop for ever (often in ``single`` on
embedded targets) and trusting ``R`` to stay a rotation, or "fixing" it with
a hand-written Gram-Schmidt when ``isrot`` starts to fail.

Run
---
    python -m lessons.l10_precision [--out DIR] [--seed N] [--quiet] [--quick]
    sandbox lesson 10
"""

from __future__ import annotations

import functools

import numpy as np
import pytransform3d.rotations as pr
from matplotlib.figure import Figure
from scipy.spatial.transform import Rotation

import sandbox
from sandbox import spatial
from sandbox.errors import ShapeError
from sandbox.lesson import Narrator

#: Number of repeated products (quick mode: a tenth).
N_PRODUCTS = 1_000_000
#: Independent chains, each with its own random small rotation.
N_CHAINS = 4
#: Size of one small rotation [rad].
STEP_ANGLE = 1e-3
#: A float32 chain is re-orthonormalized every this many products.
RENORM_EVERY = 1000
#: Lever arm used to turn a drift into a position error [m].
LEVER_M = 1.0


@functools.lru_cache(maxsize=2)
def _run_chains(seed: int, quick: bool) -> dict:
    """Run the chains once per (seed, mode); steps 1, 2 and 4 share them."""
    n = N_PRODUCTS // (10 if quick else 1)
    axes = np.random.default_rng(seed).normal(size=(N_CHAINS, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    rotvec = STEP_ANGLE * axes
    S64 = Rotation.from_rotvec(rotvec).as_matrix()
    # float32 chains: the first N_CHAINS plain, the next N_CHAINS renormalized.
    S32 = np.concatenate([S64, S64]).astype(np.float32)
    R64 = np.broadcast_to(np.eye(3), (N_CHAINS, 3, 3)).copy()
    R32 = np.broadcast_to(np.eye(3, dtype=np.float32), (2 * N_CHAINS, 3, 3)).copy()
    marks = np.unique(np.geomspace(1, n, 60).astype(int))
    record = set(marks.tolist())
    history = {"64": [], "32": [], "32r": []}
    spare64, spare32 = np.empty_like(R64), np.empty_like(R32)
    matmul = np.matmul
    for k in range(1, n + 1):
        # R = R @ dR, written into a spare buffer (no allocation per product)
        matmul(R64, S64, out=spare64)
        matmul(R32, S32, out=spare32)
        R64, spare64, R32, spare32 = spare64, R64, spare32, R32
        if k % RENORM_EVERY == 0:
            R32[N_CHAINS:] = spatial.orthonormalize(R32[N_CHAINS:])
        if k in record:
            history["64"].append(spatial.rotation_drift(R64))
            drift32 = spatial.rotation_drift(R32.astype(np.float64))
            history["32"].append(drift32[:N_CHAINS])
            history["32r"].append(drift32[N_CHAINS:])
    exact = Rotation.from_rotvec(n * rotvec).as_matrix()
    result = {
        "n": n,
        "marks": marks,
        "history": {key: np.array(v) for key, v in history.items()},
        "R64": R64,
        "R32": R32[:N_CHAINS].astype(np.float64),
        "exact": exact,
    }
    return result


def _drift_chains(nr: Narrator) -> dict:
    return _run_chains(nr.seed, nr.quick)


def step_1_drift_of_repeated_products(nr: Narrator) -> None:
    nr.step("Drift of repeated products of rotation matrices")
    c = _drift_chains(nr)
    n = c["n"]
    nr.say(
        f"""A controller or a simulator often updates an orientation by a small
        rotation every tick: R = R @ dR. We do it {n} times for {N_CHAINS}
        random axes, with |dR| = {STEP_ANGLE:g} rad, once in float64 and once in
        float32, and measure max |R^T R - I| (sandbox.spatial.rotation_drift)
        along the way."""
    )
    d64 = c["history"]["64"][-1]
    d32 = c["history"]["32"][-1]
    nr.show_value(f"drift after {n} products, float64", d64)
    nr.show_value(f"drift after {n} products, float32", d32)
    eps64, eps32 = np.finfo(np.float64).eps, np.finfo(np.float32).eps
    nr.show_value("float64 drift / (N eps64)", d64.max() / (n * eps64))
    nr.show_value("float32 drift / (N eps32)", d32.max() / (n * eps32))
    marks = c["marks"]
    lo = np.searchsorted(marks, max(100, n // 1000))
    slope32 = np.polyfit(
        np.log10(marks[lo:]), np.log10(c["history"]["32"][lo:].max(axis=1)), 1
    )[0]
    nr.show_value("growth exponent of the float32 drift (drift ~ N^p)", slope32)
    nr.check(d64.max() < 1e-9, "float64 stays orthonormal to better than 1e-9")
    nr.check(
        d32.max() > 1e3 * d64.max(),
        "float32 drifts more than a thousand times further than float64",
    )
    nr.say(
        f"""What a drift means: R no longer preserves lengths, so a point
        {LEVER_M:g} m out on the tool moves by up to about drift x {LEVER_M:g} m.
        Compared with the exact product (one rotation of N x dR):"""
    )
    stretch = np.abs(np.linalg.norm(c["R32"] @ [LEVER_M, 0, 0], axis=-1) - LEVER_M)
    nr.show_value("float32: length error of a 1 m vector", 1000 * stretch.max(), "mm")
    angle64 = _angle_from_exact(c["R64"], c["exact"])
    angle32 = _angle_from_exact(c["R32"], c["exact"])
    nr.show_value("angle from the exact rotation, float64", angle64.max(), "rad")
    nr.show_value("angle from the exact rotation, float32", angle32.max(), "rad")
    nr.check(
        angle32.max() > angle64.max(),
        "float32 also loses more of the rotation itself, not only orthonormality",
    )
    renorm = c["history"]["32r"][-1]
    nr.say(
        f"""The cure costs little: re-orthonormalize every {RENORM_EVERY} products
        (the third curve)."""
    )
    nr.show_value(f"float32 drift, renormalized every {RENORM_EVERY}", renorm)
    nr.check(
        renorm.max() < d32.max() / 10,
        "periodic re-orthonormalization keeps float32 drift 10x smaller",
    )

    fig = _drift_figure(c)
    nr.save(fig, "drift.png", caption="Drift of repeated products, float64 vs float32")


def _angle_from_exact(R, exact):
    """Angle [rad] between the repaired (orthonormalized) R and the exact rotation."""
    return spatial.rotation_angle(
        np.swapaxes(spatial.orthonormalize(R), -1, -2) @ exact
    )


def _drift_figure(c: dict) -> Figure:
    """The drift of every chain against the number of products, log-log."""
    n, marks = c["n"], c["marks"]
    eps64, eps32 = np.finfo(np.float64).eps, np.finfo(np.float32).eps
    fig = Figure(figsize=(9, 5.5))
    ax = fig.add_subplot()
    styles = (
        ("64", "float64", "#222222"),
        ("32", "float32", "#ff7f0e"),
        ("32r", f"float32, orthonormalized every {RENORM_EVERY}", "#1f77b4"),
    )
    for key, label, colour in styles:
        h = np.maximum(c["history"][key], 1e-18)
        ax.plot(marks, h.max(axis=1), color=colour, lw=2, label=f"{label} (worst)")
        ax.fill_between(marks, h.min(axis=1), h.max(axis=1), color=colour, alpha=0.2)
    for eps, name in ((eps64, "eps64"), (eps32, "eps32")):
        ax.axhline(eps, color="grey", ls=":", lw=1)
        ax.text(marks[0], eps * 1.3, name, color="grey")
    ax.set(
        xscale="log",
        yscale="log",
        xlabel="number of products R = R @ dR",
        ylabel="max |R^T R - I|",
        title=f"Drift of {N_CHAINS} chains of {n} products, |dR| = {STEP_ANGLE:g} rad",
    )
    ax.grid(True, which="major", alpha=0.3)
    ax.legend(loc="upper left")
    return fig


def step_2_svd_orthonormalization(nr: Narrator) -> None:
    nr.step("Repairing a drifted matrix: the nearest rotation, through the SVD")
    c = _drift_chains(nr)
    worst = int(np.argmax(spatial.rotation_drift(c["R32"])))
    R = c["R32"][worst]
    nr.say(
        """With R = U S V^T, the nearest orthogonal matrix in the Frobenius norm
        is U V^T: the singular values, which should all be 1, are set to 1.
        sandbox.spatial.orthonormalize does this. The worst float32 matrix:"""
    )
    s = np.linalg.svd(R, compute_uv=False)
    nr.show_value("singular values", s, digits=8)
    fixed = spatial.orthonormalize(R)
    nr.show_value("drift before", spatial.rotation_drift(R))
    nr.show_value("drift after", spatial.rotation_drift(fixed))
    change = np.linalg.norm(fixed - R)
    nr.show_value("|R_fixed - R| (Frobenius)", change)
    nr.check(
        spatial.rotation_drift(fixed) < 1e-15, "the repaired matrix is orthonormal"
    )
    nr.check(abs(np.linalg.det(fixed) - 1) < 1e-15, "and a proper rotation (det = +1)")
    nr.check(
        change < 10 * spatial.rotation_drift(R),
        "the repair moves R only by about its drift",
    )


def step_3_the_det_minus_one_case(nr: Narrator) -> None:
    nr.step("The det = -1 case: a reflection is not a noisy rotation")
    R = spatial.random_rotation(nr.rng)
    M = R.copy()
    M[:, 1] *= -1  # a y axis computed the wrong way round: left-handed
    M += 1e-3 * nr.rng.normal(size=(3, 3))
    nr.say(
        """Now a matrix that is close to orthogonal but left-handed, as when a y
        axis is built as x cross z instead of z cross x. Its nearest orthogonal
        matrix U V^T is a reflection; orthonormalize flips the singular vector of
        the smallest singular value to return the nearest *rotation*, which is
        far away:"""
    )
    U, _, Vt = np.linalg.svd(M)
    polar = U @ Vt
    fixed = spatial.orthonormalize(M)
    nr.show_value("det M", np.linalg.det(M))
    nr.show_value("det U V^T", np.linalg.det(polar))
    nr.show_value("det orthonormalize(M)", np.linalg.det(fixed))
    nr.show_value("|orthonormalize(M) - M|", np.linalg.norm(fixed - M))
    nr.check(
        np.linalg.det(polar) < 0 < np.linalg.det(fixed),
        "U V^T keeps the reflection (det -1), orthonormalize returns det +1",
    )
    nr.check(np.linalg.norm(fixed - M) > 1.0, "that rotation is far from M (> 1)")
    nr.say(
        """A distance that large means the input was never a rotation: there is
        a bug upstream, and the sandbox says so instead of repairing it. A tool
        transform with a reflection is refused:"""
    )
    T = np.eye(4)
    T[:3, :3] = np.diag([1.0, -1.0, 1.0]) @ R
    try:
        sandbox.DHRobot([sandbox.DHLink(a=1.0)], tool=T)
        message = ""
    except ShapeError as exc:
        message = str(exc)
    nr.say(f"'{message}'")
    nr.check("det -1" in message, "DHRobot refuses a left-handed tool frame")
    try:
        Rotation.from_matrix(M)
        scipy_message = ""
    except ValueError as exc:
        scipy_message = str(exc).split(" in rotation matrix")[0]
    nr.say(f"scipy refuses it too: '{scipy_message}'.")
    nr.check(bool(scipy_message), "scipy's Rotation.from_matrix raises on det -1")
    gs = pr.norm_matrix(M)
    nr.say(
        """pytransform3d's norm_matrix (Gram-Schmidt) returns a rotation without a
        word; it has silently flipped an axis:"""
    )
    nr.show_value("det norm_matrix(M)", np.linalg.det(gs))
    nr.show_value("|norm_matrix(M) - M|", np.linalg.norm(gs - M))
    nr.check(
        np.linalg.det(gs) > 0 and np.linalg.norm(gs - M) > 1.0,
        "Gram-Schmidt silently returns a rotation far from the input",
    )


def step_4_library_routines(nr: Narrator) -> None:
    nr.step("Library routines compared on drifted matrices")
    c = _drift_chains(nr)
    Rs = c["R32"]  # the float32 chains, drift ~1e-3 .. 1e-2
    methods = {
        "SVD (sandbox.spatial.orthonormalize)": lambda R: spatial.orthonormalize(R),
        "scipy Rotation.from_matrix": lambda R: Rotation.from_matrix(R).as_matrix(),
        "pytransform3d norm_matrix (Gram-Schmidt)": pr.norm_matrix,
        "pytransform3d robust_polar_decomposition": pr.robust_polar_decomposition,
    }
    nr.say(
        f"""Each routine repairs the {len(Rs)} drifted float32 matrices of step 1.
        We measure how far each moves the input (Frobenius norm; smaller is
        better, the SVD is the optimum) and what drift remains."""
    )
    distance, remaining = {}, {}
    for name, fn in methods.items():
        out = np.array([fn(R) for R in Rs])
        distance[name] = np.linalg.norm(out - Rs, axis=(-2, -1))
        remaining[name] = spatial.rotation_drift(out)
        nr.show_value(f"{name}: worst distance", distance[name].max())
        nr.show_value(f"{name}: worst drift after", remaining[name].max())
    svd = distance["SVD (sandbox.spatial.orthonormalize)"]
    nr.check(
        all(np.all(svd <= d + 1e-12) for d in distance.values()),
        "the SVD moves each matrix least of all (it is the nearest rotation)",
    )
    nr.check(
        np.allclose(distance["scipy Rotation.from_matrix"], svd, rtol=1e-6, atol=1e-12),
        "scipy's from_matrix finds the same nearest rotation",
    )
    gs = distance["pytransform3d norm_matrix (Gram-Schmidt)"]
    nr.show_value("Gram-Schmidt distance / SVD distance", gs / svd)
    nr.check(np.all(gs > svd), "Gram-Schmidt moves every matrix further than the SVD")
    nr.check(
        all(np.all(r < 1e-6) for r in remaining.values()),
        "every routine returns an orthonormal matrix (drift < 1e-6)",
    )

    fig = Figure(figsize=(9, 5))
    ax = fig.add_subplot()
    names = list(methods)
    x = np.arange(len(names))
    width = 0.8 / len(Rs)
    for j in range(len(Rs)):
        ax.bar(
            x + (j - (len(Rs) - 1) / 2) * width,
            [distance[m][j] / svd[j] for m in names],
            width,
            label=f"chain {j + 1}, drift {spatial.rotation_drift(Rs[j]):.1e}",
        )
    short = [m.replace("pytransform3d ", "pytransform3d\n") for m in names]
    short = [m.replace(" (", "\n(").replace("Rotation.", "\n") for m in short]
    ax.set_xticks(x, short, fontsize=8)
    ax.set_ylim(0.9, 1.05 * max(float((d / svd).max()) for d in distance.values()))
    ax.axhline(1.0, color="grey", lw=1, ls=":")
    ax.set(
        ylabel="distance moved / distance moved by the SVD",
        title="How far each routine moves a drifted matrix (1 = the nearest rotation)",
    )
    ax.legend(fontsize=8, loc="upper left")
    nr.save(fig, "repair_distance.png", caption="Orthonormalization routines compared")


def main(argv: list[str] | None = None) -> int:
    nr = Narrator.from_argv(argv, __file__, __doc__)
    step_1_drift_of_repeated_products(nr)
    step_2_svd_orthonormalization(nr)
    step_3_the_det_minus_one_case(nr)
    step_4_library_routines(nr)
    return nr.finish()


if __name__ == "__main__":
    raise SystemExit(main())
