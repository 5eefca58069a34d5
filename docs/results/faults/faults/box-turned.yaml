# a body turned 20-40 degrees (and moved 3-6 cm) on the table after its localization
faults:
  - {name: box-turned, when: {after: localize}, do: move, target: box, distance_m: [0.03, 0.06], angle_deg: [20, 40]}
