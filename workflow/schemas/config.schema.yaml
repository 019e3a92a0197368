$schema: "https://json-schema.org/draft/2020-12/schema"
title: vsi campaign configuration
description: >
  One campaign: a base vehicle and guideway, the axes of a parameter sweep (their cartesian
  product is the list of cases), and how the cases are batched, stored and reported.
  Numbers written as 1.0e9 (which YAML reads as strings) are taken as the numbers they mean.
type: object
additionalProperties: false
properties:
  campaign:
    type: string
    pattern: "^[A-Za-z0-9][A-Za-z0-9_.-]*$"
    description: Name of the campaign; outputs go to results/<campaign>/.
    default: default
  motion:
    type: string
    enum: [free, prescribed]
    description: Nominal motion of the vehicle, free (unknown, the paper's model) or prescribed (constant speed).
    default: free
  entry_speed:
    type: number
    exclusiveMinimum: 0
    maximum: 1000
    description: Entry speed v0 (m/s) of every case unless entry_speed is swept.
    default: 100.0
  train:
    type: [string, object, "null"]
    description: >
      A train instead of the vehicle (then vehicle is not used): an HSLM name (HSLM-A1 ...
      HSLM-A10), the path of a CSV axle list (relative to the folder the workflow runs in),
      or a mapping with name, csv or blocks and keys applied to every block (model, Vehicle
      fields, suspension, label), as vsi.trains.train_from_spec reads it. May be swept
      (sweep.train). null: a campaign of one vehicle.
    default: null
    properties:
      name: {type: string, description: "An HSLM name, HSLM-A1 ... HSLM-A10."}
      csv: {type: string, description: Path of a CSV axle list (vsi.Train.from_csv).}
      blocks: {type: array, minItems: 1, items: {type: object}, description: "Blocks, each a position (m behind the first) and Vehicle fields."}
      model: {$ref: "#/properties/vehicle/properties/model"}
      label: {type: string, description: The train's name in the results.}
      suspension:
        type: [object, "null"]
        additionalProperties: false
        description: A sprung mass on every block (vsi.Suspension); null for none.
        properties:
          mass: {type: number, exclusiveMinimum: 0, description: Sprung mass (kg).}
          stiffness: {type: number, exclusiveMinimum: 0, description: Spring stiffness (N/m).}
          damping: {type: number, minimum: 0, description: Dashpot (N s/m).}
          force_y: {type: number, description: Force on the sprung mass (N); negative is down.}
  speeds_kmh:
    type: [object, "null"]
    additionalProperties: false
    required: [start, stop, step]
    description: >
      Train campaigns: the entry speeds start, start + step, ..., stop (km/h, both ends
      included), instead of entry_speed and sweep.entry_speed; stored in m/s (entry_speed)
      and km/h (speed_kmh). null: entry_speed as for a vehicle.
    default: null
    properties:
      start: {type: number, exclusiveMinimum: 0, maximum: 3600, description: First speed (km/h).}
      stop: {type: number, exclusiveMinimum: 0, maximum: 3600, description: "Last speed (km/h), >= start."}
      step: {type: number, exclusiveMinimum: 0, description: Increment (km/h).}
  resonances:
    type: boolean
    description: >
      With speeds_kmh: add each HSLM train's resonance speeds v = f1 D / i (i = 1 ... 4, f1
      of the case's guideway, D the coach length) inside the range. Trains given as a CSV
      axle list or a list of blocks have no coach length and get none.
    default: false
  irregularity:
    type: [object, array, "null"]
    minItems: 1
    items: {type: object, $ref: "#/$defs/irregularity_term"}
    allOf: [{$ref: "#/$defs/irregularity_term"}]
    description: >
      Train campaigns: a track profile under every block (vsi.Irregularity), on the rigid
      approach and the spans alike: one term, a mapping with kind and the arguments of the
      constructor of that kind (harmonic, bump, dipped_joints, psd, csv), or a list of terms,
      summed. A psd term's seed is its seed key (default 0) or, with sweep.seed, the case's.
      null: a smooth track.
    default: null
  smooth_reference:
    type: boolean
    description: >
      With irregularity: add one smooth-track case to every combination of the other axes
      (seed -1, irregularity empty), the cases the EN 1991-2 verdict judges.
    default: false
  track:
    type: string
    enum: [ballasted, direct_fastened]
    description: >
      Track form, for the verdict's deck acceleration limit (EN 1990 A2.4.4.2.1): 3.5 m/s^2
      ballasted, 5 m/s^2 direct fastened.
    default: ballasted
  vehicle:
    type: object
    additionalProperties: false
    description: The base vehicle (vsi.Vehicle); any of its keys may be swept.
    default: {}
    properties:
      model:
        type: string
        enum: [wheel, magnet_a, magnet_b, magnet_c, force]
        description: Contact model; force is a massless moving force (prescribed motion only).
        default: wheel
      mass:
        type: number
        minimum: 0
        description: Vehicle mass M (kg); > 0 except for the force model, where it is 0.
        default: 3000.0
      rotary_inertia:
        type: number
        minimum: 0
        description: Rotary inertia I_w about the centre of mass (kg m^2); 0 unless a wheel.
        default: 135.0
      wheel_radius:
        type: number
        exclusiveMinimum: 0
        description: Wheel radius R (m).
        default: 0.3
      offset:
        type: number
        minimum: 0
        description: Distance Rbar from the beam centroid to the centre of mass (m).
        default: 0.9
      force_x:
        type: number
        description: Applied force F1 along the guideway (N).
        default: 0.0
      force_y:
        type: number
        description: Applied force F2 across the guideway (N); negative is down.
        default: -600000.0
      torque:
        type: number
        description: Applied torque T on a wheel (N m).
        default: 0.0
  guideway:
    type: object
    additionalProperties: false
    description: The base guideway (vsi.Guideway), n_spans equal spans; any key may be swept.
    default: {}
    properties:
      layout:
        type: string
        enum: [continuous, simply_supported]
        description: One continuous beam over n_spans + 1 supports, or a chain of simply supported spans.
        default: continuous
      span_length:
        type: number
        exclusiveMinimum: 0
        maximum: 10000
        description: Length L of every span (m).
        default: 24.0
      n_spans:
        type: integer
        minimum: 1
        maximum: 256
        description: Number of spans.
        default: 1
      EI:
        type: number
        exclusiveMinimum: 0
        description: Bending stiffness EI (N m^2).
        default: 1.0e+9
      EA:
        type: number
        exclusiveMinimum: 0
        description: Axial stiffness EA (N).
        default: 5.0e+9
      mass_per_length:
        type: number
        exclusiveMinimum: 0
        description: Mass per unit length A_p (kg/m).
        default: 1250.0
      damping_ratio:
        type: [number, string]
        minimum: 0
        exclusiveMaximum: 1
        if: {type: string}
        then: {enum: [eurocode]}
        description: >
          Rayleigh damping ratio of the guideway, or eurocode: the lower bound of EN 1991-2
          Table 6.6 for guideway.deck and the span length (plus the additional damping of
          eq. 6.13 with guideway.additional_damping); cases.parquet holds the number used.
        default: 0.0
      deck:
        type: [string, "null"]
        enum: [steel_composite, prestressed_concrete, reinforced_concrete, null]
        description: Deck type of Table 6.6, needed by damping_ratio eurocode.
        default: null
      additional_damping:
        type: boolean
        description: >
          With damping_ratio eurocode, add Delta zeta of EN 1991-2 eq. (6.13), the standard's
          allowance for vehicle-bridge interaction with moving forces (0 from 30 m on).
        default: false
      damping_f2:
        type: [number, string, "null"]
        exclusiveMinimum: 0
        if: {type: string}
        then: {enum: [cutoff]}
        description: >
          Second frequency (Hz) at which the Rayleigh damping has the ratio damping_ratio
          (the first is f1); cutoff, the deck's cut-off f_c = max(30 Hz, 1.5 f1, f3); null,
          4 f1 (vsi.Guideway's default). Stored as the number used (Hz; NaN for null).
        default: null
  sweep:
    type: object
    additionalProperties: false
    description: >
      Sweep axes, each a non-empty list of values; the cases are their cartesian product in
      the order the axes are written (the last axis varies fastest). A campaign file given
      with --configfile replaces this mapping as a whole.
    default: {}
    properties:
      motion: {type: array, minItems: 1, uniqueItems: true, items: {$ref: "#/properties/motion"}, description: "Motions, e.g. [free, prescribed]: each free case and its prescribed twin are compared in the report's accuracy map."}
      entry_speed: {type: array, minItems: 1, uniqueItems: true, items: {$ref: "#/properties/entry_speed"}, description: Entry speeds (m/s).}
      model: {type: array, minItems: 1, uniqueItems: true, items: {$ref: "#/properties/vehicle/properties/model"}, description: Vehicle models.}
      mass: {type: array, minItems: 1, uniqueItems: true, items: {$ref: "#/properties/vehicle/properties/mass"}, description: Vehicle masses (kg).}
      rotary_inertia: {type: array, minItems: 1, uniqueItems: true, items: {$ref: "#/properties/vehicle/properties/rotary_inertia"}, description: Rotary inertias (kg m^2).}
      wheel_radius: {type: array, minItems: 1, uniqueItems: true, items: {$ref: "#/properties/vehicle/properties/wheel_radius"}, description: Wheel radii (m).}
      offset: {type: array, minItems: 1, uniqueItems: true, items: {$ref: "#/properties/vehicle/properties/offset"}, description: Offsets Rbar (m).}
      force_x: {type: array, minItems: 1, uniqueItems: true, items: {$ref: "#/properties/vehicle/properties/force_x"}, description: Forces F1 (N).}
      force_y: {type: array, minItems: 1, uniqueItems: true, items: {$ref: "#/properties/vehicle/properties/force_y"}, description: Forces F2 (N).}
      torque: {type: array, minItems: 1, uniqueItems: true, items: {$ref: "#/properties/vehicle/properties/torque"}, description: Torques T (N m).}
      layout: {type: array, minItems: 1, uniqueItems: true, items: {$ref: "#/properties/guideway/properties/layout"}, description: Guideway layouts.}
      span_length: {type: array, minItems: 1, uniqueItems: true, items: {$ref: "#/properties/guideway/properties/span_length"}, description: Span lengths (m).}
      n_spans: {type: array, minItems: 1, uniqueItems: true, items: {$ref: "#/properties/guideway/properties/n_spans"}, description: Span counts.}
      EI: {type: array, minItems: 1, uniqueItems: true, items: {$ref: "#/properties/guideway/properties/EI"}, description: Bending stiffnesses (N m^2).}
      EA: {type: array, minItems: 1, uniqueItems: true, items: {$ref: "#/properties/guideway/properties/EA"}, description: Axial stiffnesses (N).}
      mass_per_length: {type: array, minItems: 1, uniqueItems: true, items: {$ref: "#/properties/guideway/properties/mass_per_length"}, description: Masses per length (kg/m).}
      damping_ratio: {type: array, minItems: 1, uniqueItems: true, items: {type: number, minimum: 0, exclusiveMaximum: 1}, description: Damping ratios.}
      train: {type: array, minItems: 1, items: {$ref: "#/properties/train"}, description: "Trains (train campaigns), each as train is given, e.g. [HSLM-A1, HSLM-A2]."}
      seed:
        type: [array, object]
        minItems: 1
        uniqueItems: true
        items: {type: integer, minimum: 0}
        additionalProperties: false
        required: [count]
        properties:
          count: {type: integer, minimum: 1, maximum: 100000, description: Number of seeds.}
          first: {type: integer, minimum: 0, default: 0, description: The first seed.}
        description: >
          Seeds of the psd irregularity's random phases (train campaigns with a psd term): a
          list of distinct integers >= 0, or {count, first}, the seeds first, first + 1, ...,
          first + count - 1.
  batch_size:
    type: integer
    minimum: 1
    maximum: 100000
    description: >
      At most this many cases per batch (one batch is one job, one interpreter). The number
      of batches is the smallest that respects batch_size and batch_work_s, and at least
      min_batches.
    default: 1000
  batch_work_s:
    type: number
    exclusiveMinimum: 0
    description: >
      Target estimated work of one batch (s of one core, by the cost model of
      vsi.campaign.cost): a batch job's start-up (about 2 s) is then a small share of its work.
    default: 30.0
  min_batches:
    type: integer
    minimum: 1
    maximum: 100000
    description: >
      At least this many batches (when there are as many cases), so that as many cores
      share even a small campaign.
    default: 2
  history_points_per_span:
    type: integer
    minimum: 2
    maximum: 1000000
    description: Time-history rows kept per case and span (evenly spaced in step index).
    default: 200
  solver:
    type: object
    description: Numerical options passed to vsi.simulate (validated by vsi.SolverOptions).
    default: {}
  energy_residual_threshold:
    type: number
    minimum: 0
    description: Cases whose |energy_residual| exceeds this are flagged in the report.
    default: 1.0e-6
  report_cases:
    type: array
    items: {type: string}
    uniqueItems: true
    description: >
      case_id values drawn in the time-history figures; empty picks up to six cases
      automatically (every entry speed at the largest span count, other axes at their middle value).
    default: []
$defs:
  irregularity_term:
    # keywords of a mapping only: the list form of irregularity passes them by
    required: [kind]
    properties:
      kind:
        type: string
        enum: [harmonic, bump, dipped_joints, psd, csv]
        description: >
          The constructor of vsi.Irregularity: harmonic (amplitude, wavelength, phase), bump
          (height, length, start), dipped_joints (depth, length; a chain of simply supported
          spans), psd (from_psd: spectrum, track_class, wavelengths, length, seed), csv
          (from_csv: path).
    allOf:
      - if: {type: object, required: [kind], properties: {kind: {const: harmonic}}}
        then:
          additionalProperties: false
          required: [amplitude, wavelength]
          properties:
            kind: {description: harmonic}
            amplitude: {type: number, description: "Amplitude (m): the profile is amplitude cos(2 pi s / wavelength + phase)."}
            wavelength: {type: number, exclusiveMinimum: 0, description: Wavelength (m).}
            phase: {type: number, default: 0.0, description: Phase (rad).}
      - if: {type: object, required: [kind], properties: {kind: {const: bump}}}
        then:
          additionalProperties: false
          required: [height, length, start]
          properties:
            kind: {description: bump}
            height: {type: number, description: "Height of the bump (m); negative: a dip."}
            length: {type: number, exclusiveMinimum: 0, description: Length of the bump along the guideway (m).}
            start: {type: number, description: Where it starts (m from the start of the first span).}
      - if: {type: object, required: [kind], properties: {kind: {const: dipped_joints}}}
        then:
          additionalProperties: false
          required: [depth, length]
          properties:
            kind: {description: dipped_joints}
            depth: {type: number, description: Depth of the dip at every joint between spans (m).}
            length: {type: number, exclusiveMinimum: 0, description: Length of each dip (m).}
      - if: {type: object, required: [kind], properties: {kind: {const: psd}}}
        then:
          additionalProperties: false
          required: [spectrum]
          properties:
            kind: {description: psd}
            spectrum: {type: string, enum: [fra, german_low, german_high], description: "The spectrum: fra (track classes 1 ... 6), german_low, german_high."}
            track_class: {type: [integer, "null"], minimum: 1, maximum: 6, default: null, description: The FRA track class.}
            wavelengths:
              type: array
              minItems: 2
              maxItems: 2
              items: {type: number, exclusiveMinimum: 0}
              default: [1.0, 80.0]
              description: Shortest and longest wavelength of the profile (m).
            length: {type: number, exclusiveMinimum: 0, description: "Length of the profile (m); default vsi.Irregularity.from_psd's."}
            seed: {type: integer, minimum: 0, default: 0, description: Seed of the random phases; not with sweep.seed.}
      - if: {type: object, required: [kind], properties: {kind: {const: csv}}}
        then:
          additionalProperties: false
          required: [path]
          properties:
            kind: {description: csv}
            path: {type: string, description: "A CSV profile (vsi.Irregularity.from_csv), relative to the folder the workflow runs in."}
