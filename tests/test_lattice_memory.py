"""Memory of the lattice jobs: the estimate refuses before any work, and the measured peak of
``sandpile lattice full`` and ``run`` (PNG and fields.npz included) stays within it."""

import os
import subprocess
import sys

import numpy as np
import pytest

from compare.cli import main
from lattice.memory import BYTES_PER_SITE, available_bytes, check_memory, needed_bytes
from meshes import InputError

_CLI = "import sys; from compare.cli import main; sys.exit(main(sys.argv[1:]))"


def test_estimate_and_refusal():
    assert needed_bytes(4374, "run") == BYTES_PER_SITE["run"] * 4374**2
    assert needed_bytes(100, "binary", extra_per_site=10.5) == int((BYTES_PER_SITE["binary"] + 10.5) * 100**2)
    check_memory(4374, "run", available=needed_bytes(4374, "run"))  # exactly enough is enough
    with pytest.raises(InputError, match=r"lattice size 4,374 needs about 0\.46 GB \(24 bytes per site x 19,131,876 "
                                         r"sites, job 'run'\), more than the 0\.10 GB available"):
        check_memory(4374, "run", available=10**8)
    assert 0 < available_bytes() < 1 << 62


def test_cli_refuses_before_any_work(tmp_path, capsys):
    # 1e6 x 1e6 sites need terabytes: refused at once, with the numbers, nothing written.
    out = tmp_path / "o"
    assert main(["lattice", "full", "square", "--size", "1000000", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "needs about 16000.00 GB (16 bytes per site" in err and "GB available" in err
    assert not out.exists() and list(tmp_path.iterdir()) == []


def _peak_kb(args, tmp):
    env = {**os.environ, "MPLBACKEND": "Agg"}
    p = subprocess.Popen([sys.executable, "-c", _CLI, *args, "--out", str(tmp)], env=env,
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(p.pid, 0)
    assert os.waitstatus_to_exitcode(status) == 0, p.stderr.read().decode()
    return usage.ru_maxrss  # kilobytes on Linux


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="ru_maxrss in kB is Linux's")
@pytest.mark.parametrize("job", ["full", "run"])
def test_peak_memory_per_site(tmp_path, job):
    # The square is the worst case of "run" (every site is a source site, 4 bytes each).
    # Peak at L = 2048 minus peak at L = 64 (interpreter, imports, compiled kernels: what does
    # not grow with L), per site, must stay within the 24 bytes and within the estimate
    # BYTES_PER_SITE[job] that refuses jobs. What is left in that difference besides the
    # per-site arrays is the figure (top.png draws at most 640 x 640 sites: about 25 MB, 6
    # bytes a site here, less at larger L), so the bound is conservative. Slack: 4 MB (1 byte a
    # site) for the allocator's page and arena rounding of the two runs.
    args = ["lattice", job, "square"] + (["--stop", "grains=20000", "--quiet"] if job == "run" else [])
    small = _peak_kb(args + ["--size", "64"], tmp_path / "s")
    large = _peak_kb(args + ["--size", "2048"], tmp_path / "l")
    per_site = (large - small - 4096) * 1024 / (2048**2 - 64**2)
    assert per_site <= min(24, BYTES_PER_SITE[job]), f"{per_site:.1f} bytes per site"
    assert np.load(tmp_path / "l" / "fields.npz")["height"].shape == (2048, 2048)
