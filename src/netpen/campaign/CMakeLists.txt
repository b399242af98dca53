# campaign: the Monte Carlo campaign of `netpen campaign`: the job list (sets x seeds), the resume
# rules, the aggregation of many runs' summary.json into tables and plots. Evaluation-side, above io;
# it reads run outputs, never the simulator or the onboard stack. Statistics and aggregation are plain
# functions of their inputs (stats, jobs, aggregate, plots); store.cpp is the only file that touches disk.
netpen_add_library(campaign
  SOURCES stats.cpp jobs.cpp aggregate.cpp plots.cpp store.cpp
  DEPS netpen::io nlohmann_json::nlohmann_json yaml-cpp)
