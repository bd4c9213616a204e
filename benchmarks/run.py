"""Run the uvms benchmarks: the same code as ``uvms bench`` (src/uvms/bench/bench.py).

.venv/bin/python benchmarks/run.py [--out FILE.json] [--quick] [--no-fresh]
"""

from __future__ import annotations

import sys

from uvms.cli import main

if __name__ == "__main__":
    sys.exit(main(["bench", *sys.argv[1:]]))
