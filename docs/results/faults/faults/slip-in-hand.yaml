# the held box (with its lid) slides 15 mm along the fingers of the hand holding it
faults:
  - {name: slip-in-hand, when: {after: assemble}, do: shift-in-hand, target: box, shift_m: [0.015, 0.0, 0.0]}
