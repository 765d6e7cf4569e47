# cli: the bullseye command, one file per subcommand. Argument parsing and the one
# place where errors are caught and turned into exit codes.
add_executable(bullseye
  main.cpp
  command_doctor.cpp
  command_phantom.cpp
  command_inspect.cpp
  plan_flags.cpp
  cache_flags.cpp
  command_plan.cpp
  command_experiment.cpp
  command_evaluate.cpp
  command_verify.cpp
  command_render.cpp
  command_demo.cpp
  versions.cpp
)
# versions.cpp asks ITK, VTK and the others for their version numbers only.
target_include_directories(bullseye SYSTEM PRIVATE ${ITK_INCLUDE_DIRS})
target_link_libraries(bullseye PRIVATE bullseye_pipeline CLI11::CLI11 spdlog::spdlog
  ITKCommon VTK::CommonCore assimp::assimp yaml-cpp)
bullseye_set_warnings(bullseye)
# One stable place for the command in every build tree: build/bin/bullseye.
set_target_properties(bullseye PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bin")
