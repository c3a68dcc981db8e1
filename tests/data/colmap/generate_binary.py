#!/usr/bin/env python3
"""Writes model_bin/{cameras,images,points3D}.bin: the text model in model/
(generate.py) read and written by pycolmap (PyPI), an independent
implementation of COLMAP's binary layout. tests/io/colmap_binary_test.cc
reads these files; it does not need pycolmap. Run: python3 generate_binary.py
"""
import os

import pycolmap

here = os.path.dirname(os.path.abspath(__file__))
out = os.path.join(here, "model_bin")
os.makedirs(out, exist_ok=True)
reconstruction = pycolmap.Reconstruction(os.path.join(here, "model"))
reconstruction.write_binary(out)
for extra in ("rigs.bin", "frames.bin"):  # COLMAP >= 3.12 writes these too; not read by uniat
    path = os.path.join(out, extra)
    if os.path.exists(path):
        os.remove(path)
print("pycolmap", pycolmap.__version__, "->", out)
