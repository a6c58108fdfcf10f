# scenes/proximity_planar_rest.yaml with a realistic sensor: 0.5 mm of
# Gaussian noise on every distance, an echo lost in 0.2% of the readings, and
# the normal of L_hat fitted to the four hit points. Noise keeps |e| near
# 1e-3, so the run goes to max_iterations unless a dropout stops it first
# (the host stops on a lost row: feature_lost). The seed decides which.
include: ../../../scenes/proximity_planar_rest.yaml
name: proximity_noisy
sensors:
  - name: prox
    plugin: proximity
    frame: tool
    params:
      origins: [0.04, 0.04, 0, -0.04, 0.04, 0, -0.04, -0.04, 0, 0.04, -0.04, 0]
      directions: [0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1]
      min_range: 0.02
      max_range: 1.0
      noise_sigma: 0.0005
      dropout: 0.002
      normal: fit
stop:
  max_iterations: 500
