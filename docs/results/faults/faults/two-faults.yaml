# a slip from the gripper plus the tool moved before it is picked
faults:
  - {name: slip, when: {after_event: close}, do: detach, from: gripper, target: {kind: graspable}}
  - {name: tool-moved, when: {before: pick_tool.reach}, do: move, target: {kind: tool}, distance_m: [0.03, 0.05]}
