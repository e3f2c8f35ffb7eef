"""Run the quick configuration at two commits and compare everything they wrote (a refactor check).

    python tests/helpers/same_outputs.py --before 5aa836b [--after HEAD]

Each commit is checked out into a temporary git worktree and run with this environment's Snakemake,
its own `src/` first on the path. Digests skip what differs from run to run (output_digests.py).
Exit 0 when every file is identical; otherwise the differing files are listed.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from output_digests import compare, digests  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
SNAKEMAKE = str(Path(sys.executable).parent / "snakemake")


def run_quick(ref: str, scratch: Path) -> dict[str, str]:
    tree = scratch / ref.replace("/", "_")
    subprocess.run(
        ["git", "-C", str(REPO), "worktree", "add", "--detach", str(tree), ref], check=True, capture_output=True
    )
    try:
        env = {**os.environ, "PYTHONPATH": str(tree / "src"), "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
        command = [SNAKEMAKE, "--cores", "2", "all", "ablations", "--configfile", "config/quick.yaml"]
        result = subprocess.run(command, cwd=tree, env=env, capture_output=True, text=True)
        if result.returncode != 0:
            raise SystemExit(f"{ref}: the quick run failed\n{result.stderr[-3000:]}")
        return digests(tree)
    finally:
        subprocess.run(["git", "-C", str(REPO), "worktree", "remove", "--force", str(tree)], check=True)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--before", required=True, help="git ref of the old layout")
    parser.add_argument("--after", default="HEAD", help="git ref of the new layout (default HEAD)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="same-outputs-") as scratch:
        old, new = (run_quick(ref, Path(scratch)) for ref in (args.before, args.after))
    problems = compare(old, new)
    print("\n".join(problems) or f"identical: {len(old)} files under data/ and results/")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
