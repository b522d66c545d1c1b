# Experiment results (units, summaries, CSV, markdown tables) and their PNG charts.
eta_library(eta_experiment SOURCES experiment.cpp bar_chart.cpp
  DEPS eta_core eta_opencv nlohmann_json::nlohmann_json)
