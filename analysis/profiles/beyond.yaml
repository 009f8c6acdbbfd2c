description: >-
  What goes beyond the paper, run by `make beyond`; the robustness study over seeds 0-19 (the
  sweeps and their summary), the maze's k over seeds, the Overcooked-AI human-human trials'
  kitchens and the Overcooked robot partner.
defaults:
  seed: 0
runs:
  # How often the maze's silhouette analysis picks each k over seeds 0-19, with and without the
  # smallest-cluster rule (the paper profile's maze run does one seed).
  - name: maze_k_over_seeds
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
      k_seeds: 20
  # Robustness over seeds 0-19: one run per seed of the maze's and social navigation's strategy
  # notebooks and of the maze's landmarks (no videos), then their summary. Run them under
  # `--scheduler local:N` (make beyond SCHEDULER=local:2) to spread the 60 runs over worker processes.
  - name: robustness_maze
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
      k_seeds: 1  # the sweep gives the seeds
    sweep: {seed: "0:20"}
  - name: robustness_landmarks_maze
    notebook: landmarks.ipynb
    parameters:
      task: maze
      n_trajectories: 200
      make_videos: false
      ablation_smoothing: [1.0]
      ablation_thresholds: []
      n_shuffles: 1
    sweep: {seed: "0:20"}
  - name: robustness_socialnav
    notebook: socialnav_strategies.ipynb
    parameters:
      n_games: 500
      game: ilqgames_jl
      x64: true
      scale: 0.3
      latent: response
      k_max: 8
      compare_latents: [response]
    sweep: {seed: "0:20"}
  - name: robustness
    notebook: robustness.ipynb
    after: [robustness_maze, robustness_landmarks_maze, robustness_socialnav]
    parameters:
      sweeps: [robustness_maze, robustness_landmarks_maze, robustness_socialnav]
      figure_formats: [png, pdf]
  - name: overcooked_cramped_room
    notebook: overcooked_strategies.ipynb
    parameters:
      layout: cramped_room
      k_max: 8
      min_coverage: 0.95
      n_shuffles: 3
      fps: 4
      freeze_seconds: 3.0
  - name: overcooked_asymmetric_advantages
    notebook: overcooked_strategies.ipynb
    parameters:
      layout: asymmetric_advantages
      k_max: 8
      min_coverage: 0.95
      n_shuffles: 3
      fps: 4
      freeze_seconds: 3.0
  - name: overcooked_coordination_ring
    notebook: overcooked_strategies.ipynb
    parameters:
      layout: coordination_ring
      k_max: 8
      min_coverage: 0.95
      n_shuffles: 3
      fps: 4
      freeze_seconds: 3.0
  - name: overcooked_random3
    notebook: overcooked_strategies.ipynb
    parameters:
      layout: random3
      k_max: 8
      min_coverage: 0.95
      n_shuffles: 3
      fps: 4
      freeze_seconds: 3.0
  - name: overcooked_random0
    notebook: overcooked_strategies.ipynb
    parameters:
      layout: random0
      k_max: 8
      min_coverage: 0.95
      n_shuffles: 3
      fps: 4
      freeze_seconds: 3.0
  # The Overcooked robot partner with cloned human models, one run per kitchen.
  - name: overcooked_partner_cramped_room
    notebook: overcooked_partner.ipynb
    parameters:
      layout: cramped_room
      n_games: 8
  - name: overcooked_partner_asymmetric_advantages
    notebook: overcooked_partner.ipynb
    parameters:
      layout: asymmetric_advantages
      n_games: 8
  - name: overcooked_partner_coordination_ring
    notebook: overcooked_partner.ipynb
    parameters:
      layout: coordination_ring
      n_games: 8
  - name: overcooked_partner_random3
    notebook: overcooked_partner.ipynb
    parameters:
      layout: random3
      n_games: 8
  - name: overcooked_partner_random0
    notebook: overcooked_partner.ipynb
    parameters:
      layout: random0
      n_games: 8
