# A long viaduct in free motion: the ten HSLM-A trains as blocks of mass P/g ("magnet_c":
# each axle a mass on the deck, no contact along it) over thirty 20 m simply supported
# prestressed-concrete spans (the deck of config/hslm.yaml, f1 = 4 Hz, 15 t/m, 1 % damping
# of EN 1991-2 Table 6.6), entering at 250, 300, 350 and 400 km/h and at each train's first
# resonance speed f1 D (259-389 km/h). Nothing drives the trains: the speed each one loses,
# span after span, and where its energy went (the spans' vibration, their damping, the
# impacts at the joints) are the campaign's results, with the deck check's verdict.
# 10 trains x (4 speeds + 1 resonance speed) = 50 cases, about 8 minutes on 2 cores.
#   bash scripts/campaign.sh --configfile config/viaduct.yaml   -> results/viaduct/
campaign: viaduct
motion: free
train: HSLM-A1
track: ballasted
guideway:
  layout: simply_supported
  span_length: 20.0
  n_spans: 30
  EI: 1.5563e+10
  EA: 1.0e+10
  mass_per_length: 15000.0
  damping_ratio: eurocode
  deck: prestressed_concrete
  additional_damping: false
speeds_kmh: {start: 250, stop: 400, step: 50}
resonances: true
history_points_per_span: 40
batch_work_s: 60.0
sweep:
  train: [HSLM-A1, HSLM-A2, HSLM-A3, HSLM-A4, HSLM-A5, HSLM-A6, HSLM-A7, HSLM-A8, HSLM-A9,
          HSLM-A10]
  model: [magnet_c]
