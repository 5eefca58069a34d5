# unreachable: a body teleported off the table, out of every arm's reach
faults:
  - {name: box-off-table, when: {after: localize}, do: teleport, target: box, to: [1.40, 0.0]}
