"""Regenerate the small committed meshes in this folder: `python meshes/data/make_data.py`."""

from pathlib import Path
import shutil

import meshes
from meshes.gmsh_mesh import mesh_file

#: name -> (spec, h, refine)
DATA = {
    "lshape_h0.1_refined": ("lshape", 0.1, True),
    "square_h0.1": ("square", 0.1, False),
    "vicsek2_h0.05": ("vicsek:2", 0.05, False),
}

if __name__ == "__main__":
    here = Path(__file__).resolve().parent
    for name, (spec, h, refine) in DATA.items():
        src = mesh_file(meshes.parse_base(spec), h, refine, cache=False)
        shutil.copyfile(src, here / f"{name}.msh")
        shutil.rmtree(src.parent)
        print(name, (here / f"{name}.msh").stat().st_size, "bytes")
