"""setplan-trajectories: a plan's geometric motions as time-parameterized joint trajectories
within the arms' limits (JSON and ROS 2 JointTrajectory YAML), ordered across the arms."""
