"""How often social navigation's silhouette analysis picks each k, over data seeds (not a profile run).

For each seed, the paper profile's games are solved again with that seed (500 perturbed games,
``scale = 0.3``), the converged ones are clustered on the paper profile's latent as the
``socialnav_strategies`` notebook clusters them (k from 2 to 8, the clustering's default
``min_cluster_fraction``), and the picked k is recorded with the k the best silhouette would give
without the size rule and the adjusted Rand index against the passing modes. 20 seeds of 500
solves take several minutes, too long for the paper profile; run it by hand::

    python -m analysis.robustness_k [--seeds 0-19] [--n 500] [--latent response]
        [--output-dir analysis/output/robustness_k]

It prints the per-seed table and the count of each k, and writes both as CSV and Markdown.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import pandas as pd

from stratexplain.tasks import socialnav as sn


def _seeds(text: str) -> list[int]:
    """``"0-19"`` or ``"0,3,5"`` as a list of seeds."""
    out: list[int] = []
    for part in text.split(","):
        if "-" in part:
            lo, hi = (int(v) for v in part.split("-"))
            out.extend(range(lo, hi + 1))
        else:
            out.append(int(part))
    return out


def k_counts(table: pd.DataFrame) -> pd.DataFrame:
    """How many seeds picked each k, with and without the size rule.

    Examples
    --------
    >>> table = pd.DataFrame({"k": [3, 3, 4], "k_without_fraction": [3, 5, 4]})
    >>> k_counts(table).to_dict("records")[0]
    {'k': 3, 'seeds': 2, 'seeds_without_fraction': 1}
    """
    ks = sorted(set(table["k"]) | set(table["k_without_fraction"]))
    return pd.DataFrame(
        {
            "k": ks,
            "seeds": [int((table["k"] == k).sum()) for k in ks],
            "seeds_without_fraction": [int((table["k_without_fraction"] == k).sum()) for k in ks],
        }
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=_seeds, default=_seeds("0-19"))
    parser.add_argument("--n", type=int, default=500, help="games per seed")
    parser.add_argument("--scale", type=float, default=0.3)
    parser.add_argument("--latent", default="response", choices=sn.LATENTS)
    parser.add_argument("--k-max", type=int, default=8)
    parser.add_argument("--output-dir", type=Path, default=Path("analysis/output/robustness_k"))
    args = parser.parse_args(argv)

    task = sn.SocialNavigation(perturbation_scale=args.scale)
    start = time.perf_counter()
    table = sn.k_by_seed(
        task, args.seeds, n=args.n, latent=args.latent, k_range=range(2, args.k_max + 1)
    )
    seconds = time.perf_counter() - start
    counts = k_counts(table)
    args.output_dir.mkdir(parents=True, exist_ok=True)
    for frame, name in ((table, "k_by_seed"), (counts, "k_counts")):
        frame.to_csv(args.output_dir / f"{name}.csv", index=False)
        (args.output_dir / f"{name}.md").write_text(frame.to_markdown(index=False) + "\n")
    print(
        f"latent {args.latent}, {args.n} games per seed (scale {args.scale}), "
        f"seeds {args.seeds[0]}-{args.seeds[-1]}: {seconds:.0f} s"
    )
    print(table.round(3).to_markdown(index=False))
    print()
    print(counts.to_markdown(index=False))
    return 0


if __name__ == "__main__":
    sys.exit(main())
