description: Beyond the paper's figures; the Overcooked robot partner, one run per kitchen.
defaults:
  seed: 0
runs:
  - name: overcooked_partner_cramped_room
    notebook: overcooked_partner.ipynb
    parameters:
      layout: cramped_room
      n_games: 4
  - name: overcooked_partner_asymmetric_advantages
    notebook: overcooked_partner.ipynb
    parameters:
      layout: asymmetric_advantages
      n_games: 4
  - name: overcooked_partner_coordination_ring
    notebook: overcooked_partner.ipynb
    parameters:
      layout: coordination_ring
      n_games: 4
  - name: overcooked_partner_random3
    notebook: overcooked_partner.ipynb
    parameters:
      layout: random3
      n_games: 4
  - name: overcooked_partner_random0
    notebook: overcooked_partner.ipynb
    parameters:
      layout: random0
      n_games: 4
