"""Run every benchmark in this folder, one after another: ``python benchmarks/run_all.py``.

Exits non-zero if any benchmark misses its target (each prints its own figures and verdicts).
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent


def main() -> int:
    failed = []
    for script in sorted(HERE.glob("bench_*.py")):
        print(f"\n=== {script.name} ===", flush=True)
        if subprocess.run([sys.executable, str(script)], check=False).returncode != 0:
            failed.append(script.name)
    print(
        f"\n{'all benchmarks met their targets' if not failed else 'missed: ' + ', '.join(failed)}"
    )
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
