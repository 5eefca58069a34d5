# the first inserted part comes out of its hole again (an undone effect)
faults:
  - {name: part-out, when: {after: screw}, do: detach, from: seat, target: {kind: part}}
