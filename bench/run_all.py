"""Run every benchmark under bench/ in turn and print their reports."""

import glob
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))


def main():
    """Run bench_*.py one after the other (never in parallel: 2 cores)."""
    rc = 0
    for path in sorted(glob.glob(os.path.join(HERE, 'bench_*.py'))):
        print(f'\n## {os.path.basename(path)}\n', flush=True)
        rc |= subprocess.call([sys.executable, path])
    return rc


if __name__ == '__main__':
    sys.exit(main())
