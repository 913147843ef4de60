#!/usr/bin/env python3
"""A peer workload (shared/bench/peers/*.data, LAMMPS atom_style sphere) copied k x k x k times at
the same density, ids renumbered: large packings for bench/scaling.sh and bench/gui_large.sh.
Usage: replicate_peer.py SRC.data K OUT.data"""
import sys

if len(sys.argv) != 4:
    sys.exit(__doc__)
src, k, out = sys.argv[1], int(sys.argv[2]), sys.argv[3]
lines = open(src).read().split('\n')
edge = None; atoms = []; in_atoms = False
for line in lines:
    f = line.split()
    if len(f) == 4 and f[2] == 'xlo': edge = float(f[1]) - float(f[0])
    if line.startswith('Atoms'): in_atoms = True; continue
    if in_atoms:
        if line.startswith('Velocities'): break
        if len(f) >= 7: atoms.append(f)
with open(out, 'w') as o:
    o.write(f'{src.split("/")[-1]} replicated {k}x{k}x{k} by bench/replicate_peer.py\n\n{len(atoms) * k**3} atoms\n2 atom types\n\n')
    for a in 'xyz': o.write(f'0 {edge * k!r} {a}lo {a}hi\n')
    o.write('\nAtoms # sphere\n\n')
    n = 0
    for i in range(k):
        for j in range(k):
            for l in range(k):
                for a in atoms:
                    n += 1
                    x, y, z = float(a[4]) + i * edge, float(a[5]) + j * edge, float(a[6]) + l * edge
                    o.write(f'{n} {a[1]} {a[2]} {a[3]} {x!r} {y!r} {z!r} 0 0 0\n')
