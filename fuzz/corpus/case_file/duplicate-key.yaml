case_id: a
case_id: b
segmentations: {airways: a.nii.gz, vessels: v.nii.gz, lung: l.nii.gz}
