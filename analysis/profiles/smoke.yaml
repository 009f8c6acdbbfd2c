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
  - name: study_analysis
    notebook: study_analysis.ipynb
    parameters:
      data: synthetic
      outliers: true
      reported_statistics: data/reported_statistics.csv
      figure_formats: [png]
  - name: maze_strategies
    notebook: maze_strategies.ipynb
    parameters:
      n_demonstrations: 40
      k_max: 6
      k_seeds: 2
  - name: landmarks_maze
    notebook: landmarks.ipynb
    parameters:
      task: maze
      n_trajectories: 40
      fps: 2
      freeze_seconds: 1.0
      ablation_smoothing: [1.0]
      ablation_thresholds: []
      n_shuffles: 1
  - name: explanation_text
    notebook: explanation_text.ipynb
    parameters:
      task: maze
      backend: template
      n_trajectories: 24
      k_max: 6
  - name: socialnav_strategies
    notebook: socialnav_strategies.ipynb
    parameters:
      n_games: 12
      game: ilqgames_jl
      x64: true
      scale: 0.3
      latent: response
      k_max: 6
      k_table_games: [cpp_example, ilqgames_jl]
      k_table_scales: [0.3]
      k_table_k_max: 6
      k_table_n_games: 10  # the other game's set smaller: exercises the option
  - name: robot_partner
    notebook: robot_partner.ipynb
    parameters:
      n_games: 8
      n_boot: 500
      part3_games: 8
      n_demonstrations: 40
      socialnav_solved_games: 12
      socialnav_games: 2
      figure_formats: [png]
  - name: landmarks_socialnav
    notebook: landmarks.ipynb
    parameters:
      task: socialnav
      n_trajectories: 16
      fps: 2
      frame_stride: 5
      freeze_seconds: 1.0
      ablation_smoothing: []
      ablation_thresholds: []
      n_shuffles: 1
  - name: overcooked_cramped_room
    notebook: overcooked_strategies.ipynb
    parameters:
      layout: cramped_room
      n_episodes: 24
      k_max: 4
      n_state_clusters: 6
      n_shuffles: 1
      n_null_shuffles: 2
      team_window: 3
      n_order_shuffles: 20
      sensitivity_weights: [0.1, 0.25]
      fps: 2
      frame_stride: 6
      freeze_seconds: 0.5
      video_workers: 1
      figure_formats: [png]
  - name: overcooked_partner_cramped_room
    notebook: overcooked_partner.ipynb
    parameters:
      layout: cramped_room
      replay_trials: 2
      hidden: [16]
      max_iter: 3
      k_max: 3
      n_games: 2
      game_steps: 60
      figure_formats: [png]
