# outputs: a planned case's whole output folder (plan files, results.json, the
# rendered views, the report and its exports), the one sequence `plan` and `demo`
# share. The only room that uses both the jobs and the report.
bullseye_pipeline_room(bullseye_outputs
  case_outputs.cpp
)
target_link_libraries(bullseye_outputs PUBLIC bullseye_jobs bullseye_report)
