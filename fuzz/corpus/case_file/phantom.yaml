# The synthetic phantom. Generate it first (from the repository root):
#   bullseye phantom --out output/phantom --seed 1
# Paths are relative to this file; ${BULLSEYE_PHANTOM_DIR} overrides the folder.
case_id: phantom
ct: ${BULLSEYE_PHANTOM_DIR:-../output/phantom}/ct.nii.gz
segmentations:
  airways: ${BULLSEYE_PHANTOM_DIR:-../output/phantom}/airways.nii.gz
  vessels: ${BULLSEYE_PHANTOM_DIR:-../output/phantom}/vessels.nii.gz
  lung: ${BULLSEYE_PHANTOM_DIR:-../output/phantom}/lung.nii.gz
targets:
  - from_label: ${BULLSEYE_PHANTOM_DIR:-../output/phantom}/nodules.nii.gz
    name_prefix: nodule
  - random: {count: 3, seed: 7, min_clearance_mm: 2.0}
needle: {r_min_mm: 100, max_length_mm: 150, diameter_mm: 1.0}
planner: {algorithm: rrt, evaluator: funnel, budget_s: 30, seed: 1}
output: ../output/phantom-plans
