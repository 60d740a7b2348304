#!/usr/bin/env bash
# Regenerates the committed meshes (deterministic: same gmsh, same files). Run from anywhere.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
export PYTHONPATH="$here/../python${PYTHONPATH:+:$PYTHONPATH}"
py=/usr/bin/python3
[ -x "$py" ] || py=python3
# Cantilever, d = 1, L = 10 (L/d = 10), clamped at x = 0, tip at x = 10; 4 and 8 elements across,
# swept (section triangles of h = d/N, axial layers 0.4 h), as the cantilever scene generates them.
"$py" -m lbfe.meshes cantilever --d 1 --length 10 --elements-across 4 --mesher swept -o "$here/cantilever_n4.msh"
"$py" -m lbfe.meshes cantilever --d 1 --length 10 --elements-across 8 --mesher swept -o "$here/cantilever_n8.msh"
# Unit cube, h = 1/6, faces 21..26, for the FE patch test.
"$py" -m lbfe.meshes cube --side 1 --elements-across 6 -o "$here/cube.msh"
# Sphere of diameter 1 at the origin, 8 elements across.
"$py" -m lbfe.meshes sphere --diameter 1 --elements-across 8 -o "$here/sphere_n8.msh"
# Staggered stack: d = 1, s = 2, 4 layers, 2 fibres per layer of length 4, 4 elements across.
"$py" -m lbfe.meshes stack --d 1 --s 2 --layers 4 --arrangement staggered --fibres-per-layer 2 \
  --elements-across 4 -o "$here/stack_staggered_n4.msh"
