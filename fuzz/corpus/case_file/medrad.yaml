# Med-RAD Patient1 (LIDC-IDRI, CC BY-NC-SA 4.0; see the data folder's README).
# The data are read from ${BULLSEYE_MEDRAD_DIR}, by default ../shared/data/medrad-lungs
# beside the repository. No CT intensities: the airway map is the reference grid.
case_id: medrad-patient1
segmentations:
  airways: ${BULLSEYE_MEDRAD_DIR}/Patient1/bronchialTree.nii.gz
  vessels: ${BULLSEYE_MEDRAD_DIR}/Patient1/vessels.nii.gz
  lung: ${BULLSEYE_MEDRAD_DIR}/Patient1/pleuralBoundary.nii.gz
  fissures: ${BULLSEYE_MEDRAD_DIR}/Patient1/fissures.nii.gz
targets:
  - from_label: ${BULLSEYE_MEDRAD_DIR}/Patient1/nodule.nii.gz
    name_prefix: nodule
  - name: target
    ras_file: ${BULLSEYE_MEDRAD_DIR}/Patient1/target.txt
needle:
  r_min_mm: 100
  max_length_mm: 150
  diameter_mm: 1.0
obstacles:
  fissures_are_obstacles: false
  safety_margin_mm: 0
planner:
  algorithm: rrt
  evaluator: funnel
  budget_s: 90
output: ../output/medrad-patient1
