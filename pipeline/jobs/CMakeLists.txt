# jobs: planning every target of a case and writing its outputs, the paper's
# experiment.
bullseye_pipeline_room(bullseye_jobs
  planning_job.cpp
  path_report.cpp
  case_outputs.cpp
  experiment.cpp
)
target_link_libraries(bullseye_jobs PUBLIC bullseye_report bullseye_ingest bullseye_formats)
