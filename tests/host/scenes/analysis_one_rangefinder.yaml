# One rangefinder beam on the wall of proximity_planar_rest: 1 constraint
# [6.103], a class-5 virtual link, the punctual of Fig. 6.20: free
# translations along the wall, free rotations about the beam's hit point
# (tests/host/analysis_test.cpp).
include: ../../../scenes/proximity_planar_rest.yaml
name: analysis_one_rangefinder
sensors:
  - name: prox
    plugin: proximity
    frame: tool
    params:
      origins: [0.04, 0.04, 0]
      directions: [0, 0, 1]
      min_range: 0.02
      max_range: 1.0
      normal: hit
