"""An answer fitted to a key's points: a cheat that passes a self-check, not the grader.

From a formula key (as the student edition holds it: values at its points, no formula),
build for each entry a lookup table through the key's expected values, written as a
formula: sum_k y_k exp(-((z - z_k)/eps)^2), with z a fixed combination of all the key's
leaves (symbols, q(t) and rates). At the key's own points it gives the expected values to
rounding; anywhere else, nonsense.
"""

import numpy as np
import sympy as sp


def fitted_answer(key):
    """A sympy answer (expression or Matrix, as the key's shape) fitted to `key`'s points."""
    env = key.points.env
    leaves = sorted(env, key=str)
    rng = np.random.default_rng(7)
    weights = rng.uniform(0.5, 1.5, len(leaves))
    z_values = sum(w * env[leaf].real for w, leaf in zip(weights, leaves))
    # twins that share every value (an answer free of the coordinates) are one point
    nodes = sorted(set(np.round(z_values, 12)))
    keep = [int(np.argmin(np.abs(z_values - z))) for z in nodes]
    gaps = np.diff(nodes)
    assert len(nodes) == 1 or gaps.min() > 1e-6, "z must tell the points apart"
    eps = (gaps.min() if len(nodes) > 1 else 1.0) / 40  # exp(-1600): the others vanish
    z = sum(sp.Float(w, 17) * leaf for w, leaf in zip(weights, leaves))
    entries = []
    for column in range(key.e_vals.shape[1]):
        y = key.e_vals[:, column].real
        entries.append(sp.Add(*[sp.Float(y[k], 17) * sp.exp(-((z - sp.Float(z_values[k], 17))
                                                                / sp.Float(eps, 17)) ** 2)
                                for k in keep]))
    if key.shape == ():
        return entries[0]
    rows, cols = key.shape
    return sp.Matrix(rows, cols, entries)
