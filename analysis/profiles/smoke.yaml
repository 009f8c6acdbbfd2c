description: Tiny and fast settings; the test suite executes every run of this profile.
defaults:
  seed: 0
runs:
  - name: strategy_clustering
    notebook: strategy_clustering.ipynb
    parameters:
      dataset: synthetic
      n_per_strategy: 8
      n_strategies: 3
      k_max: 5
