"""The user-study analysis of the paper (Sec. VIII), pingouin-style: ``data=, dv=, between=``.

Paper: Sec. VIII.
Guide: docs/findings.md.
"""

from stratexplain.study.analysis import *  # noqa: F403
from stratexplain.study.analysis import __all__ as _analysis
from stratexplain.study.outliers import *  # noqa: F403
from stratexplain.study.outliers import __all__ as _outliers
from stratexplain.study.parametric import *  # noqa: F403
from stratexplain.study.parametric import __all__ as _parametric
from stratexplain.study.plotting import *  # noqa: F403
from stratexplain.study.plotting import __all__ as _plotting
from stratexplain.study.posthoc import *  # noqa: F403
from stratexplain.study.posthoc import __all__ as _posthoc
from stratexplain.study.power import *  # noqa: F403
from stratexplain.study.power import __all__ as _power
from stratexplain.study.reliability import *  # noqa: F403
from stratexplain.study.reliability import __all__ as _reliability
from stratexplain.study.reported import *  # noqa: F403
from stratexplain.study.reported import __all__ as _reported
from stratexplain.study.schema import *  # noqa: F403
from stratexplain.study.schema import __all__ as _schema
from stratexplain.study.synthetic import *  # noqa: F403
from stratexplain.study.synthetic import __all__ as _synthetic

__all__ = sorted(
    {*_analysis, *_outliers, *_parametric, *_plotting, *_posthoc, *_power, *_reliability,
     *_reported, *_schema, *_synthetic}
)  # fmt: skip
