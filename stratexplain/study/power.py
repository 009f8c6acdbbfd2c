"""Power analysis of the one-way ANOVAs: participants needed to detect each reported effect.

Paper: Sec. VIII.
Guide: docs/findings.md.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
from statsmodels.stats.power import FTestAnovaPower

__all__ = ["anova_sample_size", "eta2_to_cohens_f", "power_table"]


def eta2_to_cohens_f(eta2: float | np.ndarray):
    """Cohen's f of an effect of size eta squared: ``sqrt(eta2 / (1 - eta2))``.

    Examples
    --------
    >>> round(eta2_to_cohens_f(0.2), 4)
    0.5
    """
    e = np.asarray(eta2, dtype=float)
    if np.any((e < 0) | (e >= 1)) or not np.all(np.isfinite(e)):
        raise ValueError(f"eta2: got {eta2!r}; expected values in [0, 1)")
    f = np.sqrt(e / (1 - e))
    return float(f) if f.ndim == 0 else f


def anova_sample_size(
    eta2: float, k_groups: int, power: float = 0.8, alpha: float = 0.05
) -> dict[str, float]:
    """Participants needed for a one-way ANOVA of ``k_groups`` groups to detect ``eta2``.

    Parameters
    ----------
    eta2 : float
        The effect size, in (0, 1).
    k_groups : int
        Number of groups (>= 2).
    power : float
        The wanted power, in (0, 1).
    alpha : float
        The significance level, in (0, 1).

    Returns
    -------
    dict
        ``cohens_f``, ``n_total`` (the real-valued total N statsmodels solves for),
        ``n_per_group`` (ceil(n_total / k), equal groups) and ``achieved_power`` (at that N).

    Notes
    -----
    Solves statsmodels' ``FTestAnovaPower`` (noncentral F with noncentrality :math:`f^2 N`) for the
    total N at :math:`f = \\sqrt{\\eta^2 / (1 - \\eta^2)}`.

    Examples
    --------
    >>> anova_sample_size(0.25, k_groups=4)["n_per_group"]
    10
    """
    if not 0 < eta2 < 1:
        raise ValueError(f"eta2: got {eta2!r}; expected an effect size in (0, 1)")
    if int(k_groups) != k_groups or k_groups < 2:
        raise ValueError(f"k_groups: got {k_groups!r}; expected an int >= 2")
    for name, value in (("power", power), ("alpha", alpha)):
        if not 0 < value < 1:
            raise ValueError(f"{name}: got {value!r}; expected a probability in (0, 1)")
    f = eta2_to_cohens_f(eta2)
    engine = FTestAnovaPower()
    n_total = float(
        engine.solve_power(effect_size=f, nobs=None, alpha=alpha, power=power, k_groups=k_groups)
    )
    per_group = math.ceil(n_total / k_groups)
    achieved = float(
        engine.power(effect_size=f, nobs=per_group * k_groups, alpha=alpha, k_groups=k_groups)
    )
    return {"cohens_f": f, "n_total": n_total, "n_per_group": per_group, "achieved_power": achieved}


def power_table(
    reported: pd.DataFrame, power: float = 0.8, alpha: float = 0.05, effect: str = "eta2_reported"
) -> pd.DataFrame:
    """Participants per group needed to detect each reported effect, and the study's own power.

    Parameters
    ----------
    reported : pandas.DataFrame
        The reported statistics (:func:`~stratexplain.study.load_reported_statistics`), or any
        table with ``task``, ``measure``, ``df1``, ``df2`` and the ``effect`` column.
    power, alpha : float
        Target power and significance level.
    effect : str
        The column holding eta squared: ``"eta2_reported"`` (the printed values) or
        ``"eta2_from_F"`` (from a :func:`~stratexplain.study.reported_consistency` table).

    Returns
    -------
    pandas.DataFrame
        One row per effect: ``task``, ``measure``, ``k_groups`` (df1 + 1), ``eta2``, ``cohens_f``,
        ``n_total``, ``n_per_group``, ``achieved_power``, ``N_study`` (df1 + df2 + 1) and
        ``power_at_N_study`` (the power the study's N had for an effect of this size).

    Notes
    -----
    A sample eta squared overestimates the population effect, most for small N, and the power of a
    study at its own observed effect says little about that study; read ``n_per_group`` as what a
    replication would need if the reported effects were the true ones.

    Examples
    --------
    >>> table = pd.DataFrame({"task": ["maze"], "measure": ["m"], "df1": [3], "df2": [37], "eta2_reported": [0.25]})
    >>> power_table(table)[["k_groups", "n_per_group", "N_study"]]
       k_groups  n_per_group  N_study
    0         4           10       41
    """
    need = {"task", "measure", "df1", "df2", effect}
    if not isinstance(reported, pd.DataFrame) or not need <= set(reported.columns):
        raise ValueError(
            f"reported: got {type(reported).__name__}; expected a table with columns {sorted(need)}"
        )
    rows = []
    engine = FTestAnovaPower()
    for r in reported.itertuples(index=False):
        df1, df2 = int(r.df1), int(r.df2)
        eta2 = float(getattr(r, effect))
        size = anova_sample_size(eta2, df1 + 1, power=power, alpha=alpha)
        n_study = df1 + df2 + 1
        rows.append({
            "task": r.task, "measure": r.measure, "k_groups": df1 + 1, "eta2": eta2, **size,
            "N_study": n_study,
            "power_at_N_study": float(engine.power(effect_size=size["cohens_f"], nobs=n_study,
                                                   alpha=alpha, k_groups=df1 + 1)),
        })  # fmt: skip
    return pd.DataFrame(rows)
