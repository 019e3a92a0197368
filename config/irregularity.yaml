# HSLM-A1 on a random track over the 20 m deck of config/hslm.yaml (prestressed concrete,
# f1 = 4 Hz, 15 t/m, 1 % damping of EN 1991-2 Table 6.6), in free motion. Each of its 50
# axles is a magnet of 2 t (no contact along the deck) under a sprung mass of 15.33 t on a
# spring and dashpot (body bounce 1.5 Hz, 20 % damping): 17.33 t an axle, HSLM-A1's P / g.
# The axle load P = 170 kN acts on the block and the sprung mass carries no force of its own
# (force_y 0): by superposition on the linear spring the same motion as a body whose weight
# the spring carries, and the deck and the contact-force ratios see HSLM-A1's loads.
# The track: 20 random profiles of the FRA class 5 spectrum, waves of 1 to 80 m (seeds 0 ...
# 19), which every axle rides from 100 m before the span on (solver.approach_length: some
# three decay times of the body bounce at 200 km/h); and, at each speed, one case on the
# smooth track (smooth_reference), the case the EN 1991-2 verdict judges.
# Speeds 200, 300, 400 km/h and HSLM-A1's first resonance speed f1 D = 259.2 km/h:
# 4 speeds x (20 seeds + 1 smooth) = 84 cases, about 50 s end to end on 2 cores.
#   bash scripts/campaign.sh --configfile config/irregularity.yaml   -> results/irregularity/
campaign: irregularity
motion: free
train:
  name: HSLM-A1
  model: magnet_c
  mass: 2000.0
  suspension: {mass: 15329.0, stiffness: 1.36e+6, damping: 5.8e+4, force_y: 0.0}
track: ballasted
guideway:
  layout: simply_supported
  span_length: 20.0
  n_spans: 1
  EI: 1.5563e+10
  EA: 1.0e+10
  mass_per_length: 15000.0
  damping_ratio: eurocode
  deck: prestressed_concrete
  additional_damping: false
speeds_kmh: {start: 200, stop: 400, step: 100}
resonances: true
irregularity: {kind: psd, spectrum: fra, track_class: 5, wavelengths: [1.0, 80.0]}
smooth_reference: true
solver: {approach_length: 100.0}
history_points_per_span: 100
sweep:
  seed: {count: 20, first: 0}
