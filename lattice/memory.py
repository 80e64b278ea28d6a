"""The memory a lattice job will need, against what the machine has: refused before any work."""

from __future__ import annotations

import os

from meshes.errors import InputError

__all__ = ["BYTES_PER_SITE", "available_bytes", "check_memory", "needed_bytes"]

#: Peak bytes per lattice site above the interpreter's start-up, PNG and fields.npz included,
#: by job, rounded up from /usr/bin/time -v on ``sandpile lattice full|run square`` (the worst
#: base: every site is a source site) between L = 64, 2048 and 4374 (``tests/test_lattice_memory.py``
#: checks them at L = 2048). "raster" is :func:`lattice.rasterise` alone (uint8 scanline buffers,
#: the int32 labels of the connectivity check); "full" ``sandpile lattice full`` (measured 6.8
#: bytes a site between L = 2048 and 4374: the padded int32 chamfer grid, its interior copy, the
#: mask); "run" a single-species ``sandpile lattice run`` (measured 18.0: int32 heights, int64
#: outflow, the mask, the steps grid (one byte a site), int32 source sites, then the final checks); "binary" a
#: two-species run, whose int64 stack offsets and their cumulative sum add about 40 bytes a site,
#: plus its species stack of one byte per grain of the largest stable pile (``extra_per_site``,
#: known once that pile is computed: :func:`lattice.run_binary`).
BYTES_PER_SITE = {"raster": 8, "full": 16, "run": 24, "binary": 64}


def available_bytes() -> int:
    """Memory the system can give without swapping: ``MemAvailable`` of /proc/meminfo (Linux),
    else free physical pages (``os.sysconf``)."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:  # pragma: no cover - not Linux
        pass
    try:  # pragma: no cover - not Linux
        return int(os.sysconf("SC_AVPHYS_PAGES")) * int(os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):  # pragma: no cover - no way to know
        return 1 << 62


def needed_bytes(size: int, job: str = "run", extra_per_site: float = 0.0) -> int:
    """Peak bytes a job on a ``size`` x ``size`` lattice needs: ``BYTES_PER_SITE[job] * size**2``
    (plus ``extra_per_site`` bytes a site, e.g. a binary run's stack)."""
    return int((BYTES_PER_SITE[job] + extra_per_site) * int(size) ** 2)


def check_memory(size: int, job: str = "run", extra_per_site: float = 0.0, available: int | None = None) -> None:
    """Refuse (``InputError``, with the numbers) a job whose estimate exceeds the memory available."""
    need = needed_bytes(size, job, extra_per_site)
    have = available_bytes() if available is None else int(available)
    if need > have:
        per = BYTES_PER_SITE[job] + extra_per_site
        raise InputError(
            f"lattice size {int(size):,} needs about {need / 1e9:.2f} GB ({per:g} bytes per site x "
            f"{int(size) ** 2:,} sites, job {job!r}), more than the {have / 1e9:.2f} GB available; use a smaller size"
        )
