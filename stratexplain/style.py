"""One look for every figure: colours per strategy, per agent and per explanation condition.

Paper: none (the figures' colours).
Guide: docs/outputs.md.
"""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib as mpl
import matplotlib.pyplot as plt

__all__ = [
    "AGENT_COLORS",
    "CONDITION_COLORS",
    "CONDITION_LABELS",
    "CONDITION_ORDER",
    "agent_color",
    "paper_style",
    "strategy_color",
    "strategy_colors",
]

# Okabe-Ito, a palette that stays distinguishable with colour-vision deficiencies; its blue and
# vermillion come last, since the agents (dark blue and dark red) are drawn beside strategies.
_STRATEGY_PALETTE = (
    "#E69F00",  # orange
    "#009E73",  # bluish green
    "#CC79A7",  # reddish purple
    "#56B4E9",  # sky blue
    "#F0E442",  # yellow
    "#0072B2",  # blue
    "#D55E00",  # vermillion
    "#000000",  # black
)

AGENT_COLORS: dict[str, str] = {
    "H": "#1F3A93",
    "R": "#B2182B",
    "A": "#1F3A93",
    "B": "#B2182B",
    "1": "#1F3A93",
    "2": "#B2182B",
    "3": "#4D4D4D",
}

CONDITION_ORDER: tuple[str, ...] = (
    "landmark_images",
    "landmark_videos",
    "videos",
    "no_explanation",
)
CONDITION_LABELS: dict[str, str] = {
    "landmark_images": "Landmarks",
    "landmark_videos": "Landmark videos",
    "videos": "Videos",
    "no_explanation": "No explanation",
}
CONDITION_COLORS: dict[str, str] = {
    "landmark_images": "#4C72B0",
    "landmark_videos": "#55A868",
    "videos": "#DD8452",
    "no_explanation": "#8C8C8C",
}


def strategy_color(index: int) -> str:
    """The colour of strategy cluster ``index`` (0-based), the same in every figure."""
    if index < 0:
        raise ValueError(f"index: got {index}; expected a strategy index >= 0")
    return _STRATEGY_PALETTE[index % len(_STRATEGY_PALETTE)]


def strategy_colors(indices: int | Sequence[int]) -> list[str]:
    """Colours of strategies ``range(indices)`` (an int) or of the given indices."""
    if isinstance(indices, int):
        indices = range(indices)
    return [strategy_color(int(i)) for i in indices]


def agent_color(agent: str) -> str:
    """The colour of an agent (``"H"``, ``"R"``, or ``"1"``..``"3"`` in social navigation)."""
    return AGENT_COLORS.get(str(agent), "#444444")


def paper_style() -> None:
    """Set matplotlib defaults for figures that read like a paper's (sizes, fonts, no top/right spines)."""
    mpl.rcParams.update(
        {
            "figure.dpi": 110,
            "savefig.dpi": 200,
            "savefig.bbox": "tight",
            "font.size": 10,
            "axes.titlesize": 11,
            "axes.labelsize": 10,
            "legend.fontsize": 9,
            "axes.spines.top": False,
            "axes.spines.right": False,
        }
    )
    plt.rcParams["axes.prop_cycle"] = mpl.cycler(color=list(_STRATEGY_PALETTE))
