case_id: &x a
segmentations: {airways: *x, vessels: *x, lung: *x}
targets:
  - {name: t, ras: [1, 2, 3]}
  - random: {count: 2}
