"""stratexplain: multi-agent strategy explanations for human-robot collaboration.

The pipeline of the paper, one module per stage: :mod:`~stratexplain.data` (trajectory datasets),
:mod:`~stratexplain.clustering` (strategy clusters), then landmarks, explanations, the robot partner
and the user-study analysis.
"""

from stratexplain.clustering import StrategyClusters, cluster_strategies, embed_tsne
from stratexplain.data import TrajectoryDataset, load_dataset, synthetic_dataset
from stratexplain.outputs import Outputs, read_metrics

__all__ = [
    "Outputs",
    "StrategyClusters",
    "TrajectoryDataset",
    "cluster_strategies",
    "embed_tsne",
    "load_dataset",
    "read_metrics",
    "synthetic_dataset",
]

__version__ = "0.1.0"
