"""Component supplier plugin: a Universal Robots UR5 with a parallel two-finger gripper of its own."""
