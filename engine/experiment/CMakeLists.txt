# Experiments as data: units, shards, results, summaries, CSV, markdown tables and PNG charts.
# How one unit is measured in simulation lives in sim/experiment.
eta_library(eta_experiment SOURCES experiment.cpp units.cpp bar_chart.cpp
  DEPS eta_core eta_grasp eta_opencv nlohmann_json::nlohmann_json)
