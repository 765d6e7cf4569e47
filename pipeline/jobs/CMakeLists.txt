# jobs: planning every target of a case, its results and path risks, the paper's
# experiment. Beside the report, not above it: a case's whole output folder is
# outputs/.
bullseye_pipeline_room(bullseye_jobs
  planning_job.cpp
  path_report.cpp
  route_report.cpp
  result_check.cpp
  experiment.cpp
  experiment_grid.cpp
  experiment_records.cpp
  experiment_summary.cpp
  experiment_merge.cpp
)
target_link_libraries(bullseye_jobs PUBLIC bullseye_ingest bullseye_formats)
