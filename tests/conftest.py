import os
import sys
from pathlib import Path

# One BLAS thread in every process of the suite (pytest's workers, the commands and local workers
# they start inherit it): the suite already runs a process per core, and a second BLAS thread per
# process made the dense eigenproblems (the floating frame's basis, the continuum's modes) several
# times slower whenever the cores were shared. Set before numpy's first import, which reads it.
for _variable in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")

# The tests import their own helpers (energies.py) beside the installed packages.
sys.path.insert(0, str(Path(__file__).parent))
