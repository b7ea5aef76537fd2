"""A longer fuzz run of the command line and the image readers than the test suite does.

Run:  PYTHONPATH=. .venv/bin/python benchmarks/fuzz_cli.py [--examples 2000] [--seed N]

The same draws and the same clean-outcome check as tests/test_fuzz_cli.py (tests/fuzzing.py):
exit code 0, 1 or 2, no traceback, no warning, nothing partial left behind. Hypothesis shrinks the
first failure it finds and prints it; the exit code is 1 then. Not a timing: it never runs in CI.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from hypothesis import HealthCheck, given, seed, settings  # noqa: E402

from tests.fuzzing import Case, check_clean, cli_cases, damaged_images, image_cases, prepare_folder  # noqa: E402


def _existing(folder: Path) -> set[str]:
    return {str(p.relative_to(folder)) for p in folder.rglob("*")}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--examples", type=int, default=2000, help="draws per property (default 2000)")
    ap.add_argument("--seed", type=int, default=None, help="hypothesis seed (default random)")
    args = ap.parse_args()
    config = settings(max_examples=args.examples, deadline=None, database=None,
                      suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])

    @config
    @given(cli_cases())
    def arguments(case: Case) -> None:
        with tempfile.TemporaryDirectory() as tmp:
            prepare_folder(Path(tmp))
            check_clean(case, Path(tmp), _existing(Path(tmp)))

    @config
    @given(damaged_images())
    def images(image: tuple[str, bytes]) -> None:
        ext, data = image
        with tempfile.TemporaryDirectory() as tmp:
            folder = Path(tmp)
            (folder / f"damaged{ext}").write_bytes(data)
            for case in image_cases(ext, f"damaged{ext}"):
                check_clean(case, folder, _existing(folder))

    failed = False
    for name, prop in (("command lines", arguments), ("damaged image files", images)):
        if args.seed is not None:
            prop = seed(args.seed)(prop)
        t = time.perf_counter()
        try:
            prop()
            print(f"{name}: {args.examples} draws clean in {time.perf_counter() - t:.0f} s")
        except AssertionError as err:
            failed = True
            print(f"{name}: FAILED after {time.perf_counter() - t:.0f} s: {err}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
