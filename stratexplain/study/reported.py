"""The statistics the paper reports, and checks of their internal consistency.

Paper: Sec. VIII.
Guide: docs/findings.md.
"""

from __future__ import annotations

import os
import re
from decimal import Decimal

import numpy as np
import pandas as pd
from scipy import stats

from stratexplain.study.schema import CONDITIONS, EXPLAINED_CONDITIONS, study_design

__all__ = [
    "REPORTED_COLUMNS",
    "load_reported_statistics",
    "parse_posthoc_claims",
    "reported_consistency",
]

REPORTED_COLUMNS: tuple[str, ...] = (
    "task", "measure", "hypothesis", "conditions", "df1", "df2", "F",
    "p_reported", "p_bound", "eta2_reported", "posthoc_reported",
)  # fmt: skip

_CLAIM = re.compile(
    r"^\s*(?P<A>\w+)\s*(?P<rel><|>|vs)\s*(?P<B>\w+)\s+"
    r"(?:p_bonf\s*(?P<op>[<=])\s*(?P<p>\d*\.?\d+)|(?P<ns>n\.s\.))\s*$"
)


def load_reported_statistics(path: str | os.PathLike) -> pd.DataFrame:
    """Read the paper's reported statistics, keeping every number as printed (text).

    Parameters
    ----------
    path : path-like
        ``reported_statistics.csv``.

    Returns
    -------
    pandas.DataFrame
        The columns of :data:`REPORTED_COLUMNS`, all as strings (empty cells as ""), so that the
        rounding of each printed number is known. :func:`reported_consistency` reads them.

    Examples
    --------
    >>> import io
    >>> text = "task,measure,hypothesis,conditions,df1,df2,F,p_reported,p_bound,eta2_reported,posthoc_reported\\n"
    >>> text += "maze,subjective_fluency,H1,all4,3,38,2.06,0.122,,0.14,\\n"
    >>> load_reported_statistics(io.StringIO(text)).loc[0, ["F", "p_reported", "p_bound"]].tolist()
    ['2.06', '0.122', '']
    """
    if not hasattr(path, "read") and not os.path.isfile(os.fspath(path)):
        raise ValueError(
            f"path: got {os.fspath(path)!r}; expected the reported_statistics.csv file"
        )
    frame = pd.read_csv(path, dtype=str, keep_default_na=False)
    missing = [c for c in REPORTED_COLUMNS if c not in frame.columns]
    if missing:
        raise ValueError(
            f"path: missing column(s) {missing}; expected the columns {list(REPORTED_COLUMNS)}"
        )
    return frame[list(REPORTED_COLUMNS)]


def parse_posthoc_claims(text: str) -> pd.DataFrame:
    """Split the paper's post hoc wording into one row per claim.

    Returns
    -------
    pandas.DataFrame
        Columns ``A``, ``B``, ``relation`` (``<``, ``>`` or ``vs``), ``op`` (``<``, ``=`` or ``n.s.``)
        and ``p`` (the printed p_bonf as text, "" for n.s.).

    Examples
    --------
    >>> claims = parse_posthoc_claims("videos<no_explanation p_bonf=0.04; videos vs landmark_images n.s.")
    >>> claims.values.tolist()
    [['videos', 'no_explanation', '<', '=', '0.04'], ['videos', 'landmark_images', 'vs', 'n.s.', '']]
    """
    rows = []
    for clause in filter(None, (c.strip() for c in str(text).split(";"))):
        match = _CLAIM.match(clause)
        if not match:
            raise ValueError(
                f"posthoc_reported: got {clause!r}; expected 'A<B p_bonf<0.01', 'A>B p_bonf=0.03' or 'A vs B n.s.'"
            )
        for name in ("A", "B"):
            if match[name] not in CONDITIONS:
                raise ValueError(
                    f"posthoc_reported: got condition {match[name]!r} in {clause!r}; expected one of {list(CONDITIONS)}"
                )
        rows.append({"A": match["A"], "B": match["B"], "relation": match["rel"],
                     "op": "n.s." if match["ns"] else match["op"], "p": match["p"] or ""})  # fmt: skip
    return pd.DataFrame(rows, columns=["A", "B", "relation", "op", "p"])


def _half_unit(text: str) -> float:
    """Half a unit in the last printed digit of a number: "4.11" -> 0.005, "20" -> 0.5."""
    exponent = Decimal(text.strip()).as_tuple().exponent
    return 0.5 * 10.0 ** int(exponent)


def _overlap(a: tuple[float, float], b: tuple[float, float]) -> bool:
    return max(a[0], b[0]) <= min(a[1], b[1])


def reported_consistency(
    reported: pd.DataFrame, design: pd.DataFrame | None = None
) -> pd.DataFrame:
    """Check each reported ANOVA against itself and the study design, to the printed rounding.

    Parameters
    ----------
    reported : pandas.DataFrame
        From :func:`load_reported_statistics` (numbers as printed text).
    design : pandas.DataFrame, optional
        Participants per task and condition (:func:`~stratexplain.study.study_design`, the default).

    Returns
    -------
    pandas.DataFrame
        One row per reported ANOVA: ``task``, ``measure``, ``df1``, ``df2``, ``F``,
        ``p_from_F`` (the upper tail of F(df1, df2) at the printed F), ``p_low``/``p_high`` (its
        range over F +- half a printed unit), ``p_printed`` (the reported p or bound),
        ``p_consistent``; ``eta2_from_F`` (F df1 / (F df1 + df2)), ``eta2_reported``,
        ``eta2_consistent``; ``N_implied`` (df1 + df2 + 1), ``N_design`` (participants in the
        analysed conditions), ``n_removed`` (N_design - N_implied, the outliers the paper must have
        removed), ``N_consistent`` (0 <= n_removed); ``k_consistent`` (df1 + 1 is the number of
        analysed conditions); ``posthoc_min_p_bonf_max`` (the largest value the smallest pooled-error
        Bonferroni p can take given F, see Notes), ``posthoc_consistent``; and ``all_consistent``.

    Notes
    -----
    A printed value ``v`` with last digit at :math:`10^{-d}` stands for the interval
    :math:`v \\pm 0.5\\cdot 10^{-d}`; a check passes when the interval of the recomputed value (over
    the printed F's interval) meets the interval of the printed one. A bound "<b" passes when the
    recomputed p can be below b.

    For the post hoc: with pooled-error pairwise statistics :math:`t_{ij}` (see
    :func:`~stratexplain.study.posthoc_bonferroni`), one has exactly
    :math:`F = \\sum_{i<j} (n_i + n_j) t_{ij}^2 / (N (k - 1))`, and since
    :math:`\\sum_{i<j} (n_i + n_j) = (k - 1) N` the largest :math:`t_{ij}^2` is at least F. So the
    smallest :math:`p_{bonf}` is at most :math:`\\min(1, m \\cdot 2 P(T_{df_2} > \\sqrt{F}))`,
    whatever the group sizes. The claims are consistent when some claimed or unclaimed pair can
    reach that: a claim "p_bonf=v" has the value ``v - half unit`` at its lowest, "<b" can be
    arbitrarily small, and a pair not named is taken as not significant (p_bonf >= 0.05).

    Examples
    --------
    >>> import io
    >>> text = "task,measure,hypothesis,conditions,df1,df2,F,p_reported,p_bound,eta2_reported,posthoc_reported\\n"
    >>> text += "maze,subjective_fluency,H1,all4,3,38,2.06,0.122,,0.14,\\n"
    >>> table = reported_consistency(load_reported_statistics(io.StringIO(text)))
    >>> table[["p_from_F", "eta2_from_F", "N_implied", "n_removed", "all_consistent"]].round(4)
       p_from_F  eta2_from_F  N_implied  n_removed  all_consistent
    0    0.1218       0.1399         42          1            True
    """
    design = study_design() if design is None else design
    sizes = design.set_index(["task", "condition"])["participants_after_exclusion"]
    rows = []
    for i, r in reported.reset_index(drop=True).iterrows():
        try:
            F, df1, df2 = float(r["F"]), int(r["df1"]), int(r["df2"])
        except ValueError as err:
            raise ValueError(
                f"reported: row {i}: got F={r['F']!r}, df1={r['df1']!r}, df2={r['df2']!r}; expected numbers"
            ) from err
        h = _half_unit(r["F"])
        F_lo, F_hi = F - h, F + h
        p = float(stats.f.sf(F, df1, df2))
        p_range = (float(stats.f.sf(F_hi, df1, df2)), float(stats.f.sf(F_lo, df1, df2)))
        if r["p_reported"].strip():
            hp = _half_unit(r["p_reported"])
            pv = float(r["p_reported"])
            p_ok = _overlap(p_range, (pv - hp, pv + hp))
            p_printed = r["p_reported"]
        elif r["p_bound"].strip():
            bound = r["p_bound"].strip()
            if not bound.startswith("<"):
                raise ValueError(
                    f"reported: row {i}, column 'p_bound': got {bound!r}; expected '<b'"
                )
            p_ok = p_range[0] < float(bound[1:])
            p_printed = bound
        else:
            p_ok, p_printed = False, ""
        eta = F * df1 / (F * df1 + df2)
        eta_range = (F_lo * df1 / (F_lo * df1 + df2), F_hi * df1 / (F_hi * df1 + df2))
        he = _half_unit(r["eta2_reported"])
        ev = float(r["eta2_reported"])
        eta_ok = _overlap(eta_range, (ev - he, ev + he))
        conditions = EXPLAINED_CONDITIONS if r["conditions"] == "explained3" else CONDITIONS
        n_design = int(sum(sizes.get((r["task"], c), 0) for c in conditions))
        n_implied = df1 + df2 + 1
        m = len(conditions) * (len(conditions) - 1) // 2
        # F's printed interval: the bound is loosest at its low end.
        bound_p = min(1.0, m * 2 * float(stats.t.sf(np.sqrt(F_lo), df2)))
        post_ok, claims = True, parse_posthoc_claims(r["posthoc_reported"])
        if len(claims):
            lows = []
            for c in claims.itertuples(index=False):
                if c.op == "<":
                    lows.append(0.0)
                elif c.op == "=":
                    lows.append(float(c.p) - _half_unit(c.p))
                else:
                    lows.append(0.05)
            named = len(claims)
            lows += [0.05] * (m - named)  # pairs the paper does not name: not significant
            post_ok = min(lows) <= bound_p
        rows.append({
            "task": r["task"], "measure": r["measure"], "df1": df1, "df2": df2, "F": F,
            "p_from_F": p, "p_low": p_range[0], "p_high": p_range[1], "p_printed": p_printed,
            "p_consistent": bool(p_ok), "eta2_from_F": eta, "eta2_reported": ev,
            "eta2_consistent": bool(eta_ok), "N_implied": n_implied, "N_design": n_design,
            "n_removed": n_design - n_implied, "N_consistent": bool(n_design >= n_implied),
            "k_consistent": bool(df1 + 1 == len(conditions)),
            "posthoc_min_p_bonf_max": bound_p, "posthoc_consistent": bool(post_ok),
        })  # fmt: skip
    table = pd.DataFrame(rows)
    checks = [
        "p_consistent",
        "eta2_consistent",
        "N_consistent",
        "k_consistent",
        "posthoc_consistent",
    ]
    table["all_consistent"] = table[checks].all(axis=1)
    return table
