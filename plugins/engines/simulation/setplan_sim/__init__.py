"""setplan-sim: a SAPIEN 3 scene built from a cell's world description (the arms and bodies its
geometric level plans with), PD tracking of trajectories, cameras, grasp and attachment
physics, and the event-driven "sim" executor. Names no arm model, product or cell
(docs/engines.md)."""
