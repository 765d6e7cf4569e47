# A case with a misspelt key: `bullseye inspect` must exit 2 with one line.
case_id: typo
segmentaions:
  airways: airways.nii.gz
