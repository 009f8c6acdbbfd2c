description: The paper's settings; `make reproduce` executes every run of this profile (what goes
  beyond the paper, the robustness study and the Overcooked kitchens, is in the `beyond` profile).
defaults:
  seed: 0
# What each run took on a quiet 2-core machine: the driver starts the longest first (robot_partner
# before the runs that wait for socialnav_strategies' games) until the output folder's
# run_summary.json has durations of its own.
expected_seconds:
  socialnav_strategies: 200
  robot_partner: 72
  landmarks_socialnav: 60
  explanation_text_socialnav: 30
  landmarks_maze: 30
  maze_strategies: 25
  explanation_text: 15
  strategy_clustering: 11
  study_analysis: 9
runs:
  - name: strategy_clustering
    notebook: strategy_clustering.ipynb
    parameters:
      dataset: synthetic
      n_per_strategy: 60
      n_strategies: 3
      k_max: 8
  - name: study_analysis
    notebook: study_analysis.ipynb
    parameters:
      data: synthetic
      outliers: true
      reported_statistics: data/reported_statistics.csv
      figure_formats: [png, pdf]
  - name: maze_strategies
    notebook: maze_strategies.ipynb
    parameters:
      n_demonstrations: 200
      rationality: 3.0
      pause_prob: 0.04
      detour_prob: 0.3
      max_steps: 150
      n_points: 20
      k_max: 8
      min_cluster_fraction: 0.05
      k_seeds: 1  # the k-over-seeds table over seeds 0-19 is the beyond profile's maze_k_over_seeds
  - name: landmarks_maze
    notebook: landmarks.ipynb
    parameters:
      task: maze
      n_trajectories: 200
      fps: 4
      freeze_seconds: 10.0
      critical_threshold: 0.6931471805599453  # ln 2 nats (one bit), the library's default
      smoothing: 0.5  # Dirichlet(1/2), the library's default
      # Each labelling and smoothing of the ablation runs its own permutation test (B >= m / 0.05
      # permutations; a shuffled labelling scores ~590 states): fewer rows than before.
      ablation_smoothing: [0.1, 2.0]
      ablation_thresholds: [0.25, 0.5, 1.0]
      n_shuffles: 1
  - name: explanation_text
    notebook: explanation_text.ipynb
    parameters:
      task: maze
      backend: template
      n_trajectories: 200
      k_max: 8
  - name: socialnav_strategies
    notebook: socialnav_strategies.ipynb
    parameters:
      n_games: 500
      game: ilqgames_jl  # the paper's game (iLQGames.jl); cpp_example is the benchmark game
      x64: true
      scale: 0.3
      latent: response
      k_max: 8
      # The k table (issue 24): both games x perturbation scales 0.3, 0.6, 1.0 x four latents x
      # the 5% rule on and off, 48 cells, k = 2..12; each game set solved once (artefact cache).
      k_table_games: [cpp_example, ilqgames_jl]
      k_table_scales: [0.3, 0.6, 1.0]
      k_table_k_max: 12
  - name: explanation_text_socialnav
    notebook: explanation_text.ipynb
    parameters:
      wait_for_dataset: 120.0  # until socialnav_strategies starts solving the games (then: its lock)
      task: socialnav
      backend: template
      n_trajectories: 500
      k_max: 8
  - name: robot_partner
    notebook: robot_partner.ipynb
    parameters:
      n_games: 200
      ablation_robots: [landmarks, wrong_landmarks, shuffled_landmarks, eq3_first_landmark, reactive]
      n_boot: 2000
      part3_games: 200
      beta: 2.0
      partner_types: [follower, random, switcher, pauser]
      max_steps: 150
      n_demonstrations: 200
      min_coverage: 0.95
      identify_within: 10
      socialnav_solved_games: 100
      socialnav_scale: 0.3
      socialnav_games: 20
      figure_formats: [png, pdf]
  - name: landmarks_socialnav
    notebook: landmarks.ipynb
    parameters:
      wait_for_dataset: 120.0  # until socialnav_strategies starts solving the games (then: its lock)
      task: socialnav
      n_trajectories: 500
      fps: 10
      freeze_seconds: 10.0
      critical_threshold: 0.6931471805599453  # ln 2 nats (one bit), the library's default
      # The critical states' permutation test is the shuffled-label null (thousands of
      # labellings); a shuffled labelling's own test would cost minutes of Gaussian policies.
      ablation_smoothing: []
      ablation_thresholds: [0.25, 0.5, 1.0]
      n_shuffles: 0
