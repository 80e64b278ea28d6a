"""Time Gmsh meshing of minkowski:3 (1756 boundary vertices) at h = 0.005, uniform and corner-refined.

Run: ``python3 run.py bench mesh`` (bypasses the cache; one run each, the
machine is shared, so read the times as +-20 %).
"""

import shutil
import time

import meshes
from meshes.gmsh_mesh import _mesh


def main() -> None:
    base = meshes.parse_base("minkowski:3")
    print(f"minkowski:3: {base.n_vertices} vertices, {len(base.reflex_vertices)} reflex; gmsh {__import__('gmsh').__version__}")
    for refine in (False, True):
        t0 = time.perf_counter()
        path, m = _mesh(base, 0.005, refine, None, None, None, None, cache=False)
        dt = time.perf_counter() - t0
        q = meshes.mesh_quality(m)
        shutil.rmtree(path.parent)
        print(f"h = 0.005 refine={refine!s:5}: {dt:6.2f} s  {q['n_elements']:>7} triangles  "
              f"{q['n_nodes']:>6} nodes  min angle {q['min_angle']:.1f} deg  (mesh + write + read + check)")


if __name__ == "__main__":
    main()
