"""The growth of a pile as an animated GIF: the screening made visible.

A run is watched through its checkpoint: with ``checkpoint_every = 0`` ``lattice.run`` writes
its state after every kernel call, i.e. every ``series_every`` grains (and every 2**24 moves),
and then calls ``progress``; :class:`FrameRecorder` reads the heights and the outflow from the
file there. The run itself is the same bit for bit as without the recorder, whatever the stop
rule. Each frame keeps a downsampled copy (at most ``max_side`` per side: heights as uint16,
active perimeter sinks as a bool block maximum), and at most ``max_frames`` frames are kept:
past that, the capture interval doubles and only the frames on its grid stay, so memory stays
bounded by ``max_frames * max_side**2 * 3`` bytes whatever the run's length.

A run given its own checkpoint can be resumed, frames included: the recorder keeps its frames
in a file beside the checkpoint (:func:`frames_file`, rewritten after each capture) and, started
again on that checkpoint, reads them back and first takes the frame the interrupted run owed at
the checkpoint's grain count (an interrupt ends the run after its last kernel call, before
its progress call). The frames are then those of the uninterrupted run, bit for bit.

Drawing: matplotlib (Agg, headless) draws the static parts once and each frame's changing
artists over them (blitting), pillow writes the GIF with one palette for all frames; one panel
per run side by side: the top view in sand colours by height, the perimeter in black, the
perimeter sinks that have received a grain in red (lit as they start to receive), and a caption
with the grain count and the active perimeter fraction.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

import numpy as np

__all__ = ["FrameRecorder", "animated_run", "frames_file", "growth_animation", "growth_runs", "write_growth_gif"]

#: RGBA bytes of an inactive (transparent) and an active (red) perimeter sink.
_RED = np.array([[0, 0, 0, 0], [255, 0, 0, 255]], np.uint8)


def frames_file(checkpoint) -> Path:
    """The file of a recorder's frames beside the run's checkpoint: ``X.npz`` -> ``X.frames.npz``."""
    p = Path(checkpoint)
    return p.with_name(p.stem + ".frames.npz")


class FrameRecorder:
    """Downsampled frames of one run, read from its checkpoint file after each kernel call.

    Parameters
    ----------
    mask : ndarray of bool, shape (L, M)
    checkpoint : path
        The file the run checkpoints to (``checkpoint_every=0``).
    every : int
        Grains between frames (the run's ``series_every``).
    max_frames, max_side : int
        The memory bound (see the module docstring).
    persist : bool
        Keep the frames in :func:`frames_file` after each capture, so that :meth:`resume` can
        read them back when the run is resumed from its checkpoint.
    """

    def __init__(self, mask, checkpoint, every: int, *, max_frames: int = 60, max_side: int = 200,
                 neighbours: int = 4, persist: bool = False):
        import lattice

        from compare.pile3d import downsample_step

        self.mask = np.asarray(mask, bool)
        self.path = Path(checkpoint)
        self.every = int(every)
        self.max_frames = int(max_frames)
        self.step = downsample_step(self.mask.shape, max_side)
        self.sinks = lattice.perimeter_sinks(self.mask, neighbours)  # padded, as the run's outflow
        self.n_sinks = int(self.sinks.sum())
        self.frames: list[dict] = []
        self._next = self.every
        self.store = frames_file(self.path) if persist else None
        # What a frames file must match to be this recorder's (the run's own parameters apart).
        self._settings = {"every": self.every, "max_frames": self.max_frames, "step": self.step,
                          "shape": list(self.mask.shape)}
        self._run = ""  # the checkpoint's parameters, read at each capture

    def __call__(self, dropped, max_grains=None, reason=None):
        if dropped < self._next and reason is None:
            return
        if reason == "seconds":  # a time budget is no end (the run goes on from its checkpoint): not stored
            self._save()
            store, self.store = self.store, None
        self._next = (dropped // self.every + 1) * self.every
        self.capture(dropped, final=reason is not None)
        if reason == "seconds":
            self.store = store

    def capture(self, dropped: int, final: bool = False) -> None:
        """Read the checkpoint now (``final``: the run's last state, kept through any thinning)."""
        from compare.pile3d import _block_any, _strided

        L, M = self.mask.shape
        with np.load(self.path) as z:
            h = z["h"].reshape(L + 2, M + 2)[1:-1, 1:-1]
            active = (z["outflow"].reshape(L + 2, M + 2) > 0) & self.sinks
            self._run = str(z["params"])
        self.frames.append({"grains": int(dropped), "height": _strided(h, self.step).astype(np.uint16),
                            "active": _block_any(active, self.step),
                            "active_fraction": float(active.sum() / max(1, self.n_sinks))})
        while len(self.frames) > self.max_frames:
            # Capture half as often and keep the frames on the coarser grid (and the latest).
            self.every *= 2
            keep = self.frames[-1:] if final else []
            self.frames = [f for f in self.frames[: len(self.frames) - len(keep)] if f["grains"] % self.every == 0] + keep
            self._next = (dropped // self.every + 1) * self.every
        self._save()

    def _save(self) -> None:
        """Write the frames and the capture state to :attr:`store` atomically (temporary file, rename)."""
        if self.store is None or not self.frames:
            return
        meta = {**self._settings, "run": self._run, "every_now": self.every, "next": self._next}
        tmp = self.store.with_name(self.store.name + ".tmp")
        with open(tmp, "wb") as f:
            np.savez(f, meta=np.array(json.dumps(meta)), grains=np.array([g["grains"] for g in self.frames]),
                     height=np.stack([g["height"] for g in self.frames]),
                     active=np.stack([g["active"] for g in self.frames]),
                     active_fraction=np.array([g["active_fraction"] for g in self.frames]))
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, self.store)

    def resume(self) -> None:
        """Before a run resumes from :attr:`path`: read the frames back and take the one owed there.

        Raises ``InputError`` (naming the checkpoint) when a frame is due by the checkpoint's
        grain count but the frames file is missing or is another run's.
        """
        from lattice import _kernels as K
        from meshes.errors import InputError

        with np.load(self.path) as z:
            run, dropped, reason = str(z["params"]), int(z["cnt"][K.DROPPED]), str(z["reason"]) or None
        meta = None
        if self.store is not None and self.store.exists():
            with np.load(self.store) as f:
                meta = json.loads(str(f["meta"]))
                if meta["run"] == run and all(meta[k] == v for k, v in self._settings.items()):
                    self.frames = [{"grains": int(g), "height": h, "active": a, "active_fraction": float(r)}
                                   for g, h, a, r in zip(f["grains"], f["height"], f["active"], f["active_fraction"])]
                    self.every, self._next, self._run = meta["every_now"], meta["next"], run
                else:
                    meta = None
        if meta is None and (dropped >= self.every or reason is not None):
            raise InputError(f"checkpoint {str(self.path)!r}: its animation frames before {dropped:,} grains are lost "
                             f"({str(frames_file(self.path))!r} is missing or another run's), so the animation cannot "
                             f"be resumed; delete {str(self.path)!r} to start afresh")
        if not (self.frames and self.frames[-1]["grains"] == dropped):
            self(dropped, None, reason)  # the progress call the interrupt cut off, if it was a capture


def animated_run(mask, z, *, binary: bool = False, mix: float = 0.5, every: int, max_frames: int = 60,
                 max_side: int = 200, checkpoint=None, progress=None, **kw):
    """``lattice.run`` (or ``run_binary``) with a :class:`FrameRecorder`; returns ``(result, recorder)``.

    ``every``: grains between frames (it becomes the run's ``series_every``). ``checkpoint``: the
    run's own checkpoint file (a temporary one by default), resumed from with its frames when it
    exists (the frames in :func:`frames_file` beside it); ``progress`` is called too.
    """
    import lattice

    from compare.pieces import scratch_dir

    with tempfile.TemporaryDirectory(prefix="sandpile-growth-", dir=scratch_dir()) as d:
        ckpt = Path(checkpoint) if checkpoint is not None else Path(d) / "run.npz"
        rec = FrameRecorder(mask, ckpt, every, max_frames=max_frames, max_side=max_side,
                            neighbours=kw.get("neighbours", 4), persist=checkpoint is not None)
        if ckpt.exists():
            rec.resume()

        def hook(dropped, max_grains, reason):
            rec(dropped, max_grains, reason)
            if progress is not None:
                progress(dropped, max_grains, reason)

        fn = lattice.run_binary if binary else lattice.run
        args = (mask, z, mix) if binary else (mask, z)
        res = fn(*args, series_every=int(every), checkpoint=ckpt, checkpoint_every=0.0, progress=hook, **kw)
        if not rec.frames or rec.frames[-1]["grains"] != res.grains_dropped:
            rec.capture(res.grains_dropped, final=True)
    return res, rec


def write_growth_gif(path, recorders, titles, base=None, *, fps: float = 6.0) -> dict:
    """Draw the recorders' frames side by side into an animated GIF; returns frames, pixels and bytes.

    Runs with fewer frames hold their last frame. ``base``: its rings are drawn as the perimeter
    (else the mask's outline).
    """
    from matplotlib import colormaps

    from compare.figures import _plt

    plt = _plt()
    n = len(recorders)
    fig, axes = plt.subplots(1, n, figsize=(3.6 * n, 4.0), dpi=80, squeeze=False)
    axes = axes[0]
    nf = max(len(r.frames) for r in recorders)
    luts, arts, per = {}, [], []  # per: the perimeter (or the mask's outline) of each panel
    for ax, rec, title in zip(axes, recorders, titles):
        L = max(rec.mask.shape)
        ext = (0, rec.mask.shape[0] / L, 0, rec.mask.shape[1] / L)
        top = max(1, max(int(f["height"].max()) for f in rec.frames))
        mk = rec.mask[rec.step // 2::rec.step, rec.step // 2::rec.step]
        ax.set_facecolor("0.3")
        ax.imshow(np.ma.masked_where(~mk.T, np.ones(mk.T.shape)), origin="lower", extent=ext, cmap="gray",
                  vmin=0, vmax=1.2, interpolation="nearest")
        f0 = rec.frames[0]
        # Frames are drawn as RGBA bytes (a look-up table of the colour map, transparent where there
        # is no grain): the colours the colour map gives, without a colour mapping per frame.
        lut = colormaps["YlOrBr"](np.arange(top + 1) / top, bytes=True)
        lut[0] = 0
        im = ax.imshow(lut[f0["height"].T], origin="lower", extent=ext, interpolation="nearest")
        # Sinks are on the padded grid: sink (i, j) of the padded grid is centred at ((i - 1/2) a, (j - 1/2) a).
        pad_ext = (-rec.step / L, (f0["active"].shape[0] - 1) * rec.step / L,
                   -rec.step / L, (f0["active"].shape[1] - 1) * rec.step / L)
        act = ax.imshow(_RED[f0["active"].T.astype(np.uint8)], origin="lower", extent=pad_ext, interpolation="nearest")
        if base is not None:
            from compare.figures import _perimeter

            per.append(_perimeter(ax, base, lw=0.6))
        else:
            per.append(ax.contour(np.linspace(0, ext[1], rec.mask.shape[0]), np.linspace(0, ext[3], rec.mask.shape[1]),
                                  rec.mask.T.astype(float), [0.5], colors="k", linewidths=0.6))
        ax.set_xlim(-0.02, 1.02)
        ax.set_ylim(-0.02, 1.02)
        ax.set_xticks([])
        ax.set_yticks([])
        ax.set_title(title, fontsize=8)
        cap = ax.text(0.5, -0.06, "", transform=ax.transAxes, ha="center", va="top", fontsize=8)
        arts.append((rec, im, act, cap))
        luts[ax] = lut
    fig.tight_layout()
    # The static parts (background, base, titles) are drawn once; each frame restores them and
    # draws its changing artists, and the spines over them, in the order a full draw would: the
    # same pixels for about 60 % of the CPU of a full canvas draw per frame.
    over = [[im, act, line, *ax.spines.values(), cap] for (_, im, act, cap), ax, line in zip(arts, axes, per)]
    for a in (a for o in over for a in o):
        a.set_animated(True)
    fig.canvas.draw()
    static = fig.canvas.copy_from_bbox(fig.bbox)
    rgb = []
    for k in range(nf):
        fig.canvas.restore_region(static)
        for (rec, im, act, cap), ax, o in zip(arts, axes, over):
            f = rec.frames[min(k, len(rec.frames) - 1)]
            im.set_data(luts[ax][f["height"].T])
            act.set_data(_RED[f["active"].T.astype(np.uint8)])
            cap.set_text(f"{f['grains']:,} grains, active perimeter {f['active_fraction']:.3f}")
            for a in o:
                ax.draw_artist(a)
        rgb.append(np.asarray(fig.canvas.buffer_rgba())[..., :3].copy())
    plt.close(fig)
    _save_gif(path, rgb, fps)
    h, w = rgb[0].shape[:2]
    return {"frames": int(nf), "width": int(w), "height": int(h), "bytes": int(Path(path).stat().st_size)}


def _save_gif(path, rgb, fps):
    from PIL import Image

    # One palette for every frame (taken from the last, the fullest), so colours do not flicker.
    pal = Image.fromarray(rgb[-1]).quantize(colors=128, method=Image.Quantize.MEDIANCUT)
    frames = [Image.fromarray(a).quantize(palette=pal, dither=Image.Dither.NONE) for a in rgb]
    frames[0].save(path, save_all=True, append_images=frames[1:], duration=int(1000 / fps), loop=0,
                   optimize=False)


def growth_runs(lat, zcs=(1, 4), *, grains_per_site: float = 8.0, frames: int = 40, seed: int = 0):
    """The centre-fed runs of :func:`growth_animation`: ``(recorders, info)`` without the GIF.

    ``info`` holds ``grains_per_frame``, ``final_active_fraction`` per z_c, ``base``, ``L``,
    ``zcs``, ``grains`` and ``titles`` (one per run, for :func:`write_growth_gif`).
    """
    G = max(1, int(round(grains_per_site * lat.n_sites)))
    every = max(1, G // int(frames))
    recs, finals = [], []
    for z in zcs:
        res, rec = animated_run(lat.mask, z, every=every, max_frames=frames + 1, source="centre",
                                stop=f"grains={G}", seed=seed)
        recs.append(rec)
        finals.append(res.active_perimeter_fraction)
    return recs, {"grains_per_frame": every, "final_active_fraction": finals, "base": lat.name, "L": lat.size,
                  "zcs": list(zcs), "grains": G, "titles": [f"{lat.name}, L={lat.size}, z_c={z}" for z in zcs]}


def growth_animation(path, lat, zcs=(1, 4), *, grains_per_site: float = 8.0, frames: int = 40, seed: int = 0) -> dict:
    """Centre-fed piles on ``lat`` at each z_c of ``zcs``, side by side in one GIF.

    Returns
    -------
    dict
        ``frames``, ``width``, ``height``, ``bytes`` of the GIF, ``grains_per_frame``,
        ``final_active_fraction`` per z_c, ``base``, ``L``, ``zcs``, ``grains``.
    """
    recs, info = growth_runs(lat, zcs, grains_per_site=grains_per_site, frames=frames, seed=seed)
    return {**write_growth_gif(path, recs, info.pop("titles"), lat.base), **info}
