# inspect: net inspection on single images (twine, mesh openings, damage candidates, fouling).
# Onboard: never depends on sim/ and never sees ground truth.
netpen_add_library(inspect DEPS netpen::core)
