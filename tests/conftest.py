import sys
from pathlib import Path

# The tests import their own helpers (energies.py) beside the installed packages.
sys.path.insert(0, str(Path(__file__).parent))
