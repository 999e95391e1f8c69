"""The fix bloodlb/fluid test drivers' helpers. The generic ones live in python/bloodlb.py (on
PYTHONPATH for every test, with tools/); they stay importable from here under the same names."""
from bloodlb import (HEADER, Checks, box, parse_args, read_dump, run_lammps,  # noqa: F401
                     sheared_stencil, thermo, write_atoms_data, write_particles)
from vti import read_vti  # noqa: F401
