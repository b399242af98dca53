# mapping: tag map + TagSLAM-compatible YAML, survey recordings, Ceres map builder, localizer.
# Onboard: depends on vision and io, never on sim.
# internal/: the pieces of the map builder and the localizer (namespace netpen::mapping::internal),
# not part of the public interface.
netpen_add_library(mapping
  SOURCES tag_map.cpp recording.cpp localizer.cpp map_builder.cpp
          internal/pinhole.cpp internal/rig_observation.cpp internal/rig_residual.cpp
          internal/robust_loss.cpp internal/rig_pose_solver.cpp internal/pose_uncertainty.cpp internal/net_panel.cpp
          internal/preintegration.cpp internal/sensor_priors.cpp internal/odometry_chain.cpp
          internal/map_graph.cpp internal/keyframes.cpp internal/map_problem.cpp internal/graph_init.cpp
          internal/body_priors.cpp internal/marginal_covariance.cpp internal/tag_residual.cpp
  DEPS netpen::vision netpen::io Ceres::ceres)
