"""``python -m validation <subcommand>``: the command line (validation/cli)."""

import sys

from validation.cli import main

if __name__ == "__main__":
    sys.exit(main(prog="python -m validation"))
