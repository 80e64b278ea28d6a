"""Stand-in task kinds for the sweep runner's tests: pure numpy, cheap, seeded, able to fail."""

import os
import time

import numpy as np

from compare.sweep.kinds import Kind, Param, choice, positive_int


def noise(params, seed, folder, scratch):
    """Draw ``n`` normals from ``default_rng(seed)``; save them; return their mean and maximum.

    ``mode="raise"`` raises (a task failure), ``mode="die"`` kills the worker process (a crash),
    ``mode="slow"`` sleeps 0.2 s first (for kill tests).
    """
    if params["mode"] == "raise":
        raise RuntimeError(f"deliberate failure for n={params['n']}")
    if params["mode"] == "die":
        os._exit(3)
    if params["mode"] == "slow":
        time.sleep(0.2)
    x = np.random.default_rng(seed).standard_normal(params["n"])
    np.save(folder / "draws.npy", x)
    return {"mean": float(x.mean()), "max": float(x.max()), "count": int(x.size), "positive": bool(x.mean() > 0)}


NOISE = Kind(
    name="noise",
    params={
        "n": Param(positive_int, axis=True, doc="number of draws"),
        "mode": Param(choice("ok", "raise", "die", "slow"), default="ok", axis=True),
    },
    run=noise,
    random=True,
    label=("n", "mode"),
)

KINDS = {"noise": NOISE}
