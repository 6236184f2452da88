"""``python -m limbkit.benchmark``: compute the stored BROAD and smartphone benchmark results and publish them."""

from __future__ import annotations

import argparse
from pathlib import Path

from limbkit.benchmark.broad_study import run_ahrs_check, run_broad_benchmark
from limbkit.benchmark.tyrex import run_tyrex_benchmark
from limbkit.results import publishing, reports_folder


def main(argv=None) -> int:
    """``python -m limbkit.benchmark [--broad] [--tyrex] [--out DIR] [--data DIR] [--no-ahrs]``."""
    parser = argparse.ArgumentParser(
        prog="python -m limbkit.benchmark", description="Compute the BROAD and smartphone benchmark results."
    )
    parser.add_argument("--broad", action="store_true", help="run the BROAD study (default when none is chosen)")
    parser.add_argument("--tyrex", action="store_true", help="run the smartphone study")
    parser.add_argument("--out", type=Path, help="results folder (default reports/results of the repository)")
    parser.add_argument("--broad-data", type=Path, help="folder of the BROAD trials")
    parser.add_argument("--tyrex-data", type=Path, help="folder of the tyrex dataset")
    parser.add_argument(
        "--ahrs",
        choices=("madgwick", "mahony"),
        action="append",
        help="run the slow ahrs adapter check of this filter (repeatable; run in parallel processes)",
    )
    args = parser.parse_args(argv)
    if not args.broad and not args.tyrex and not args.ahrs:
        args.broad = args.tyrex = True
    # This command is how the stored results are made: it writes them into the published reports folder.
    with publishing(args.out if args.out is not None else reports_folder()):
        for name in args.ahrs or ():
            run_ahrs_check(name, args.broad_data, args.out)
        if args.broad:
            run_broad_benchmark(args.broad_data, args.out)
        if args.tyrex:
            run_tyrex_benchmark(args.tyrex_data, args.out)
    return 0
