"""Component supplier plugin: a Franka Panda arm with its two-finger gripper."""
