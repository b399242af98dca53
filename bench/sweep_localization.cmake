# Per-frame localization on tank-loop vs turbidity (issue 4): re-renders a survey's true trajectory.
netpen_add_bench(sweep_localization SOURCES sweep_localization.cpp DEPS netpen::mission netpen::mapping netpen::sim
                 netpen::vision netpen::io)
