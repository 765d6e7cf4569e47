# An outside project using the installed bullseye::core, as a research group adding
# the funnel metric to its own planner would (tests/install/check_install.sh).
cmake_minimum_required(VERSION 3.18)
project(bullseye_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(bullseye 0.1 REQUIRED)
add_executable(score_straight_plan score_straight_plan.cpp)
target_link_libraries(score_straight_plan PRIVATE bullseye::core)
