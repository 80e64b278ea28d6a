"""The 3-D view (compare.pile3d) and the growth animation (compare.growth): bounded, headless, faithful."""

import numpy as np

import lattice
from compare import Lattice
from compare.growth import animated_run, growth_animation
from compare.pile3d import _block_any, downsample_step, pile_rgb, plot_pile3d, write_pile3d


def test_downsampling_bounds_the_field_and_keeps_one_site_ridges():
    assert downsample_step((4374, 4374), 1000) == 5 and downsample_step((100, 80), 1000) == 1
    r = np.zeros((4374, 4374), bool)
    r[2001, :] = True  # a one-site ridge on a row no stride hits
    b = _block_any(r, 5)
    assert b.shape == (875, 875) and b[400].all() and b.sum() == 875


def test_hillshade_lights_the_west_side():
    # A ridge along y: the west slope (rising to the east) faces a light from the west.
    i = np.arange(41)
    h = np.repeat((20 - np.abs(i - 20))[:, None], 30, axis=1)
    m = np.ones_like(h, bool)
    img, hs = pile_rgb(h, m, step=1, exaggeration=1.0)
    assert img.shape == (30, 41, 3) and hs.shape == (41, 30)
    west, east = img[:, 5].mean(), img[:, 35].mean()
    assert west > east + 0.1


def test_pile3d_png(tmp_path):
    lat = Lattice("vicsek:2", 27)
    r = lat.run_binary((5, 4, 3, 3), source="centre", stop="grains=2000")
    info = write_pile3d(tmp_path / "p.png", lat.full_pile(2), lat.mask, title="full")
    assert info == {"step": 1, "shape": [27, 27], "panels": 1}
    plot_pile3d(tmp_path / "b.png", r.height, r.mask, top_species=r.top_species)
    from PIL import Image

    for name in ("p.png", "b.png"):  # a PNG with a picture in it: more than background and one colour
        with Image.open(tmp_path / name) as im:
            assert im.format == "PNG" and len(set(im.convert("RGB").getdata())) > 2


def test_animated_run_is_the_run_and_frames_match_it(tmp_path):
    lat = Lattice("minkowski:2", 52)
    G = 3 * lat.n_sites
    res, rec = animated_run(lat.mask, 2, every=G // 6, max_frames=10, source="centre", stop=f"grains={G}", seed=2)
    direct = lattice.run(lat.mask, 2, source="centre", stop=f"grains={G}", seed=2)
    assert np.array_equal(res.height, direct.height) and np.array_equal(res.outflow, direct.outflow)
    assert [f["grains"] for f in rec.frames] == [k * (G // 6) for k in range(1, 7)] + ([G] if G % 6 else [])
    last = rec.frames[-1]
    assert np.array_equal(last["height"], direct.height) and last["active_fraction"] == direct.active_perimeter_fraction
    # Each frame is the state a run stopped there reaches.
    k = G // 6 * 2
    mid = lattice.run(lat.mask, 2, source="centre", stop=f"grains={k}", seed=2)
    assert np.array_equal(rec.frames[1]["height"], mid.height)


def test_frame_cap_thins_frames_and_keeps_the_last(tmp_path):
    lat = Lattice("vicsek:2", 27)
    G = 40 * 50
    res, rec = animated_run(lat.mask, 1, every=50, max_frames=8, source="centre", stop=f"grains={G}")
    assert len(rec.frames) <= 8 and rec.frames[-1]["grains"] == G
    g = [f["grains"] for f in rec.frames]
    assert g == sorted(g) and len(set(np.diff(g[:-1]))) == 1  # evenly spaced after thinning
    assert g[0] % rec.every == 0 and rec.every >= 50 * G / 50 / 8


def test_growth_gif(tmp_path):
    from PIL import Image

    info = growth_animation(tmp_path / "g.gif", Lattice("vicsek:2", 27), (1, 4), grains_per_site=2, frames=4)
    im = Image.open(tmp_path / "g.gif")
    assert im.n_frames == info["frames"] == 5 and im.size == (info["width"], info["height"])
    assert info["final_active_fraction"][0] >= info["final_active_fraction"][1]


def test_lattice_cli_writes_pile3d_and_growth_gif(tmp_path, capsys):
    import json

    from PIL import Image

    from compare.cli import main

    out = tmp_path / "run"
    assert main(["lattice", "run", "vicsek:2", "--size", "27", "--stop", "grains=3000", "--animate", "500",
                 "--out", str(out), "--quiet"]) == 0
    m = json.loads((out / "metrics.json").read_text())
    im = Image.open(out / "growth.gif")
    assert im.n_frames == m["growth_gif"]["frames"] == 6 and (out / "pile3d.png").stat().st_size > 0
    assert main(["lattice", "full", "vicsek:2", "--size", "27", "--out", str(tmp_path / "full")]) == 0
    assert (tmp_path / "full" / "pile3d.png").stat().st_size > 0
    # Frames come at the series samples: a different --series-every is refused before any output.
    bad = tmp_path / "bad"
    assert main(["lattice", "run", "vicsek:2", "--size", "27", "--stop", "grains=3000", "--animate", "500",
                 "--series-every", "100", "--out", str(bad)]) == 2
    assert "--series-every" in capsys.readouterr().err and not bad.exists()


def _same_frames(a, b):
    assert [f["grains"] for f in a.frames] == [f["grains"] for f in b.frames]
    for f, g in zip(a.frames, b.frames):
        assert np.array_equal(f["height"], g["height"]) and np.array_equal(f["active"], g["active"])
        assert f["active_fraction"] == g["active_fraction"]
    assert a.every == b.every


def test_an_interrupted_animated_run_resumes_with_every_frame(tmp_path):
    import os
    import signal

    import pytest

    from lattice.checkpoint import Interrupted
    from meshes.errors import InputError

    lat = Lattice("vicsek:2", 27)
    kw = dict(every=50, max_frames=8, source="centre", stop=f"grains={40 * 50}", seed=3)
    ref_res, ref = animated_run(lat.mask, 1, **kw)
    sent = []

    def interrupt(dropped, max_grains, reason):  # SIGINT once, mid-run, past a thinning of the frames
        if dropped >= 1150 and not sent:  # stops after the next kernel call, at 1200: a frame is owed there
            sent.append(dropped)
            os.kill(os.getpid(), signal.SIGINT)

    ckpt = tmp_path / "run.checkpoint.npz"
    with pytest.raises(Interrupted):
        animated_run(lat.mask, 1, checkpoint=ckpt, progress=interrupt, **kw)
    res, rec = animated_run(lat.mask, 1, checkpoint=ckpt, **kw)
    assert np.array_equal(res.height, ref_res.height)
    _same_frames(rec, ref)
    # Without the frames' record the animation cannot be resumed: refused, naming the checkpoint.
    sent.clear()
    with pytest.raises(Interrupted):
        animated_run(lat.mask, 1, checkpoint=tmp_path / "b.npz", progress=interrupt, **kw)
    (tmp_path / "b.frames.npz").unlink()
    with pytest.raises(InputError, match="b.npz.*frames"):
        animated_run(lat.mask, 1, checkpoint=tmp_path / "b.npz", **kw)
